//! The measurement file: a header row naming the columns (case-insensitive, extra columns
//! ignored), `#` comment lines and blank lines anywhere, then one row per sample. Cells are
//! separated by commas, trimmed, and may be wrapped in double quotes (with no comma inside).
//!
//! Each row gives the nominal orientation by one of three column sets and the measured one by
//! one of three (see [`NominalColumns`], [`MeasuredColumns`]); a set given twice, or given in
//! part, is an error of the header.

use std::io::BufRead;

/// A bad measurement file: where (the line, and the column where there is one) and what.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "{file}{}: {}{what}",
    if *line > 0 { format!(":{line}") } else { String::new() },
    column.as_ref().map(|c| format!("column {c}: ")).unwrap_or_default()
)]
pub struct InputError {
    pub file: String,
    /// 1-based line of the file (0: the file as a whole).
    pub line: usize,
    pub column: Option<String>,
    pub what: String,
}

/// Where a row's nominal orientation comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NominalColumns {
    /// `q1_deg, q2_deg, q3_deg`: the commanded joints, through the robot's DK.
    Joints([usize; 3]),
    /// `nominal_qw, nominal_qx, nominal_qy, nominal_qz`: a unit quaternion, scalar first.
    Quaternion([usize; 4]),
    /// `nominal_phi_deg, nominal_theta_deg, nominal_sigma_deg`: T&T angles of the robot.
    TiltTorsion([usize; 3]),
}

/// Where a row's measured orientation comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeasuredColumns {
    /// `measured_qw, measured_qx, measured_qy, measured_qz`.
    Quaternion([usize; 4]),
    /// `measured_r11 ... measured_r33`, row-major.
    Matrix([usize; 9]),
    /// `measured_a, measured_b, measured_c`: Euler angles of `--euler`.
    Euler([usize; 3]),
}

const JOINTS: [&str; 3] = ["q1_deg", "q2_deg", "q3_deg"];
const NOMINAL_QUATERNION: [&str; 4] = ["nominal_qw", "nominal_qx", "nominal_qy", "nominal_qz"];
const NOMINAL_TT: [&str; 3] = ["nominal_phi_deg", "nominal_theta_deg", "nominal_sigma_deg"];
const MEASURED_QUATERNION: [&str; 4] = ["measured_qw", "measured_qx", "measured_qy", "measured_qz"];
const MEASURED_MATRIX: [&str; 9] = [
    "measured_r11",
    "measured_r12",
    "measured_r13",
    "measured_r21",
    "measured_r22",
    "measured_r23",
    "measured_r31",
    "measured_r32",
    "measured_r33",
];
const MEASURED_EULER: [&str; 3] = ["measured_a", "measured_b", "measured_c"];

impl NominalColumns {
    /// The set's name, as the summary reports it.
    pub fn kind(&self) -> &'static str {
        match self {
            NominalColumns::Joints(_) => "joints",
            NominalColumns::Quaternion(_) => "quaternion",
            NominalColumns::TiltTorsion(_) => "tilt_torsion",
        }
    }

    fn columns(&self) -> &[usize] {
        match self {
            NominalColumns::Joints(c) | NominalColumns::TiltTorsion(c) => c,
            NominalColumns::Quaternion(c) => c,
        }
    }
}

impl MeasuredColumns {
    /// The set's name, as the summary reports it.
    pub fn kind(&self) -> &'static str {
        match self {
            MeasuredColumns::Quaternion(_) => "quaternion",
            MeasuredColumns::Matrix(_) => "matrix",
            MeasuredColumns::Euler(_) => "euler",
        }
    }

    fn columns(&self) -> &[usize] {
        match self {
            MeasuredColumns::Quaternion(c) => c,
            MeasuredColumns::Matrix(c) => c,
            MeasuredColumns::Euler(c) => c,
        }
    }
}

/// The header's reading: which columns hold what.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The header's names as written.
    pub names: Vec<String>,
    pub pose: Option<usize>,
    pub nominal: NominalColumns,
    pub measured: MeasuredColumns,
}

/// One data row: its line, its cells, and the values of the layout's columns. Filled in place
/// by [`Rows::next_row`], so that reading a file allocates nothing per row.
#[derive(Clone, Debug, Default)]
pub struct Row {
    pub line: usize,
    /// The line as written (for the per-sample output).
    pub text: String,
    /// The pose's identifier: the `pose` cell, or else the nominal cells as written (visits of
    /// one commanded pose share them).
    pub pose: String,
    /// The nominal set's values, in the set's order (3 or 4 of them).
    pub nominal: [f64; 4],
    /// The measured set's values, in the set's order (3, 4 or 9 of them).
    pub measured: [f64; 9],
}

/// What a column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Pose,
    Nominal(usize),
    Measured(usize),
    Ignored,
}

/// A reader of the file's rows, after its header.
pub struct Rows<R> {
    reader: R,
    file: String,
    pub layout: Layout,
    roles: Vec<Role>,
    line: usize,
}

/// Whether a line carries nothing: blank, or a `#` comment.
fn is_comment(line: &str) -> bool {
    let t = line.trim();
    t.is_empty() || t.starts_with('#')
}

/// The cells of a line: split at commas, trimmed, unquoted.
fn cells(line: &str) -> impl Iterator<Item = &str> {
    line.split(',').map(|c| {
        let c = c.trim();
        c.strip_prefix('"').and_then(|c| c.strip_suffix('"')).unwrap_or(c)
    })
}

/// The longest line read, bytes: a row of a few dozen numbers takes a few hundred.
pub const MAX_LINE: u64 = 1 << 16;

/// One line of `reader` appended to `buffer`, at most [`MAX_LINE`] bytes (a file with no line
/// breaks, such as a device's endless zeros, is refused rather than read whole): its length,
/// zero at the end; the reason where it cannot be read.
fn read_bounded<R: BufRead>(reader: &mut R, buffer: &mut String) -> Result<usize, String> {
    let n = std::io::Read::take(reader.by_ref(), MAX_LINE + 1)
        .read_line(buffer)
        .map_err(|e| format!("cannot read: {e}"))?;
    if n as u64 > MAX_LINE {
        return Err(format!("a line longer than {MAX_LINE} bytes: not a CSV file of samples"));
    }
    Ok(n)
}

impl<R: BufRead> Rows<R> {
    /// Reads the header of `reader` (`file` names it in errors).
    pub fn open(mut reader: R, file: &str) -> Result<Self, InputError> {
        let mut line = 0;
        let mut buffer = String::new();
        let at = |line: usize, what: String| InputError { file: file.to_owned(), line, column: None, what };
        loop {
            buffer.clear();
            let n = read_bounded(&mut reader, &mut buffer).map_err(|e| at(line + 1, e))?;
            if n == 0 {
                return Err(at(0, "empty: no header row and no samples".to_owned()));
            }
            line += 1;
            if !is_comment(&buffer) {
                break;
            }
        }
        let names: Vec<String> = cells(buffer.trim_end_matches(['\n', '\r'])).map(str::to_owned).collect();
        let layout = Layout::of(&names).map_err(|what| at(line, what))?;
        let mut roles = vec![Role::Ignored; names.len()];
        if let Some(c) = layout.pose {
            roles[c] = Role::Pose;
        }
        for (k, &c) in layout.nominal.columns().iter().enumerate() {
            roles[c] = Role::Nominal(k);
        }
        for (k, &c) in layout.measured.columns().iter().enumerate() {
            roles[c] = Role::Measured(k);
        }
        Ok(Rows { reader, file: file.to_owned(), layout, roles, line })
    }

    /// Reads the next data row into `row` and parses it; `None` at the end of the file.
    pub fn next_row(&mut self, row: &mut Row) -> Option<Result<(), InputError>> {
        Some(match self.read_line(row)? {
            Ok(()) => self.parse(row),
            Err(e) => Err(e),
        })
    }

    /// Reads the next data line into `row.text` (its line in `row.line`), not yet parsed.
    pub fn read_line(&mut self, row: &mut Row) -> Option<Result<(), InputError>> {
        loop {
            row.text.clear();
            match read_bounded(&mut self.reader, &mut row.text) {
                Ok(0) => return None,
                Ok(_) => {}
                Err(e) => return Some(Err(self.error(self.line + 1, None, e))),
            }
            self.line += 1;
            if !is_comment(&row.text) {
                let end = row.text.trim_end_matches(['\n', '\r']).len();
                row.text.truncate(end);
                row.line = self.line;
                return Some(Ok(()));
            }
        }
    }

    fn error(&self, line: usize, column: Option<usize>, what: String) -> InputError {
        InputError { file: self.file.clone(), line, column: column.map(|c| self.layout.names[c].clone()), what }
    }

    /// Parses the line read into `row` (see [`Rows::read_line`]).
    pub fn parse(&self, row: &mut Row) -> Result<(), InputError> {
        let line = row.line;
        let width = self.layout.names.len();
        let mut count = 0;
        row.pose.clear();
        let composed = self.layout.pose.is_none();
        for (c, cell) in cells(&row.text).enumerate() {
            count += 1;
            let Some(role) = self.roles.get(c) else { continue };
            let number = || -> Result<f64, InputError> {
                match cell.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    Ok(_) => Err(self.error(line, Some(c), format!("{cell:?} is not a finite number"))),
                    Err(_) if cell.is_empty() => Err(self.error(line, Some(c), "empty cell".to_owned())),
                    Err(_) => Err(self.error(line, Some(c), format!("{cell:?} is not a number"))),
                }
            };
            match *role {
                Role::Pose if cell.is_empty() => return Err(self.error(line, Some(c), "empty cell".to_owned())),
                Role::Pose => row.pose.push_str(cell),
                Role::Nominal(k) => {
                    row.nominal[k] = number()?;
                    if composed {
                        // The nominal cells in the set's order, as written.
                        if k > 0 {
                            row.pose.push(',');
                        }
                        row.pose.push_str(cell);
                    }
                }
                Role::Measured(k) => row.measured[k] = number()?,
                Role::Ignored => {}
            }
        }
        if count < width {
            let missing = &self.layout.names[count];
            let what = format!("{count} cells where the header names {width} columns: no cell for column {missing}");
            return Err(self.error(line, None, what));
        }
        if count > width {
            let what =
                format!("{count} cells where the header names {width} columns: cell {} has no column", width + 1);
            return Err(self.error(line, None, what));
        }
        if composed {
            // Written in column order above: rebuilt in the set's order where they differ.
            let columns = self.layout.nominal.columns();
            if columns.windows(2).any(|w| w[0] > w[1]) {
                let text = row.text.clone();
                let all: Vec<&str> = cells(&text).collect();
                row.pose = columns.iter().map(|&c| all[c]).collect::<Vec<_>>().join(",");
            }
        }
        Ok(())
    }

    /// An error at `row` (for what the row's values mean, found by the caller).
    pub fn row_error(&self, row: &Row, column: Option<usize>, what: String) -> InputError {
        InputError {
            file: self.file.clone(),
            line: row.line,
            column: column.map(|c| self.layout.names[c].clone()),
            what,
        }
    }
}

impl Layout {
    /// The layout of the header `names`: every name once; exactly one complete set of each.
    fn of(names: &[String]) -> Result<Self, String> {
        let lower: Vec<String> = names.iter().map(|n| n.to_ascii_lowercase()).collect();
        for (k, n) in lower.iter().enumerate() {
            if n.is_empty() {
                return Err(format!("header: column {} has no name", k + 1));
            }
            if lower[..k].contains(n) {
                return Err(format!("header: column {:?} named twice", names[k]));
            }
        }
        let find = |name: &str| lower.iter().position(|n| n == name);
        // A set: all of its columns, none, or an error naming the missing ones.
        let set = |set: &[&str]| -> Result<Option<Vec<usize>>, String> {
            let found: Vec<Option<usize>> = set.iter().map(|n| find(n)).collect();
            match found.iter().filter(|f| f.is_some()).count() {
                0 => Ok(None),
                k if k == set.len() => Ok(Some(found.into_iter().flatten().collect())),
                _ => {
                    let missing: Vec<&str> =
                        set.iter().zip(&found).filter(|(_, f)| f.is_none()).map(|(n, _)| *n).collect();
                    Err(format!("header: {} given without {}", set.join(","), missing.join(",")))
                }
            }
        };
        let nominal = [
            set(&JOINTS)?.map(|c| NominalColumns::Joints([c[0], c[1], c[2]])),
            set(&NOMINAL_QUATERNION)?.map(|c| NominalColumns::Quaternion([c[0], c[1], c[2], c[3]])),
            set(&NOMINAL_TT)?.map(|c| NominalColumns::TiltTorsion([c[0], c[1], c[2]])),
        ];
        let measured = [
            set(&MEASURED_QUATERNION)?.map(|c| MeasuredColumns::Quaternion([c[0], c[1], c[2], c[3]])),
            set(&MEASURED_MATRIX)?.map(|c| MeasuredColumns::Matrix(std::array::from_fn(|k| c[k]))),
            set(&MEASURED_EULER)?.map(|c| MeasuredColumns::Euler([c[0], c[1], c[2]])),
        ];
        let one = |sets: Vec<Option<String>>, what: &str, options: &str| -> Result<(), String> {
            let given: Vec<String> = sets.into_iter().flatten().collect();
            match given.len() {
                0 => Err(format!("header: no {what} orientation: give {options}")),
                1 => Ok(()),
                _ => Err(format!("header: ambiguous {what} orientation: {} are all given", given.join(" and "))),
            }
        };
        one(
            nominal.iter().map(|s| s.map(|s| s.kind().to_owned())).collect(),
            "nominal",
            "q1_deg,q2_deg,q3_deg or nominal_qw,nominal_qx,nominal_qy,nominal_qz or nominal_phi_deg,nominal_theta_deg,nominal_sigma_deg",
        )?;
        one(
            measured.iter().map(|s| s.map(|s| s.kind().to_owned())).collect(),
            "measured",
            "measured_qw,measured_qx,measured_qy,measured_qz or measured_r11 ... measured_r33 or measured_a,measured_b,measured_c",
        )?;
        Ok(Layout {
            names: names.to_vec(),
            pose: find("pose"),
            nominal: nominal.into_iter().flatten().next().expect("one set"),
            measured: measured.into_iter().flatten().next().expect("one set"),
        })
    }

    /// The column of the `k`-th value of the nominal set.
    pub fn nominal_column(&self, k: usize) -> usize {
        self.nominal.columns()[k]
    }

    /// The column of the `k`-th value of the measured set.
    pub fn measured_column(&self, k: usize) -> usize {
        self.measured.columns()[k]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open(text: &str) -> Result<Rows<&[u8]>, InputError> {
        Rows::open(text.as_bytes(), "m.csv")
    }

    #[test]
    fn headers_are_read_whatever_their_case_order_and_extra_columns() {
        let rows = open("# a comment\n\nMeasured_QX,pose,extra,nominal_qw,nominal_qx,nominal_qy,nominal_qz,measured_qw,measured_qy,measured_qz\n").unwrap();
        assert_eq!(rows.layout.pose, Some(1));
        assert_eq!(rows.layout.nominal, NominalColumns::Quaternion([3, 4, 5, 6]));
        assert_eq!(rows.layout.measured, MeasuredColumns::Quaternion([7, 0, 8, 9]));
    }

    #[test]
    fn bad_headers_say_what_is_wrong() {
        let cases = [
            ("", "empty"),
            ("# only a comment\n", "empty"),
            ("measured_qw,measured_qx,measured_qy,measured_qz\n", "no nominal orientation"),
            ("q1_deg,q2_deg,q3_deg\n", "no measured orientation"),
            (
                "q1_deg,q2_deg,q3_deg,nominal_qw,nominal_qx,nominal_qy,nominal_qz,measured_a,measured_b,measured_c\n",
                "ambiguous nominal",
            ),
            ("q1_deg,q2_deg,measured_a,measured_b,measured_c\n", "without q3_deg"),
            ("q1_deg,q2_deg,q3_deg,Q1_DEG,measured_a,measured_b,measured_c\n", "named twice"),
        ];
        for (text, needle) in cases {
            let Err(e) = open(text) else { panic!("{text:?} accepted") };
            let message = e.to_string();
            assert!(message.contains(needle) && message.starts_with("m.csv:"), "{text:?}: {message}");
        }
    }

    #[test]
    fn rows_give_their_values_or_name_the_bad_cell() {
        let text = "pose,q1_deg,q2_deg,q3_deg,measured_a,measured_b,measured_c\n\
                    p1, 1, 2, 3, 0.1, 0.2, 0.3\n# between\n\"p2\",1,2,3,0.1,0.2,0.3\n\
                    p3,1,x,3,0.1,0.2,0.3\np4,1,2,3,0.1,0.2\np5,1,2,3,0.1,NaN,0.3\n,1,2,3,0.1,0.2,0.3\n\
                    p6,1,2,3,0.1,0.2,0.3,9\n";
        let mut rows = open(text).unwrap();
        let mut row = Row::default();
        rows.next_row(&mut row).unwrap().unwrap();
        assert_eq!((row.line, row.pose.as_str(), &row.nominal[..3]), (2, "p1", &[1.0, 2.0, 3.0][..]));
        rows.next_row(&mut row).unwrap().unwrap();
        assert_eq!((row.line, row.pose.as_str()), (4, "p2"));
        let errors: Vec<String> =
            std::iter::from_fn(|| rows.next_row(&mut row)).map(|r| r.unwrap_err().to_string()).collect();
        assert_eq!(
            errors,
            [
                "m.csv:5: column q2_deg: \"x\" is not a number",
                "m.csv:6: 6 cells where the header names 7 columns: no cell for column measured_c",
                "m.csv:7: column measured_b: \"NaN\" is not a finite number",
                "m.csv:8: column pose: empty cell",
                "m.csv:9: 8 cells where the header names 7 columns: cell 8 has no column",
            ]
        );
    }

    #[test]
    fn without_a_pose_column_visits_share_their_nominal_cells() {
        let text = "nominal_phi_deg,nominal_theta_deg,nominal_sigma_deg,measured_qw,measured_qx,measured_qy,measured_qz\n\
                    10,20,30,1,0,0,0\n10, 20 ,30,1,0,0,0\n10,20,31,1,0,0,0\n";
        let mut rows = open(text).unwrap();
        let mut row = Row::default();
        let poses: Vec<String> = std::iter::from_fn(|| rows.next_row(&mut row).map(|r| r.map(|()| row.pose.clone())))
            .map(Result::unwrap)
            .collect();
        assert_eq!(poses, ["10,20,30", "10,20,30", "10,20,31"]);
    }
}
