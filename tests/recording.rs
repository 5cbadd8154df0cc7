//! The recording, decoded with the crate's own decoder: a redacted snapshot of what is
//! logged (entity paths, archetypes, timelines, numeric summaries of the maps), map values
//! against the engine's direct output, determinism, and a complete decode.

use assert_cmd::Command;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rotacc::robot::WorkingMode;
use rotacc::sweep::{Grid, Raster, SweepParams, sweep_slice};
use std::collections::BTreeMap;
use std::path::Path;

/// The paper's grid (N = 3), unless a test names another method.
const ARGS: [&str; 8] = ["--sigma", "0,120", "--pixels", "31", "--samples", "3", "--eps", "0.02"];

fn record_with(path: &Path, extra: &[&str]) {
    let method: &[&str] = if extra.contains(&"--method") { &[] } else { &["--method", "grid"] };
    Command::cargo_bin("rotacc")
        .unwrap()
        .args(ARGS)
        .args(method)
        .args(extra)
        .args(["-q", "-o", path.to_str().unwrap()])
        .assert()
        .success();
}

/// Records into a fresh temporary directory (kept alive by the returned handle) and decodes.
fn recorded() -> (tempfile::TempDir, std::path::PathBuf, Vec<Chunk>, usize) {
    recorded_with(&[])
}

/// [`recorded`] with extra command-line arguments.
fn recorded_with(extra: &[&str]) -> (tempfile::TempDir, std::path::PathBuf, Vec<Chunk>, usize) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.rrd");
    record_with(&path, extra);
    let (chunks, blueprint_msgs) = decode(&path);
    (dir, path, chunks, blueprint_msgs)
}

/// Every recording-store chunk, decoded, and the number of blueprint messages. Panics on a
/// decode error, trailing bytes, or any warning the decoder logs.
fn decode(path: &Path) -> (Vec<Chunk>, usize) {
    let (chunks, blueprint) = decode_stores(path);
    (chunks, blueprint.len())
}

/// The recording's chunks and the blueprint's, decoded. Panics on a decode error, trailing
/// bytes, or any warning the decoder logs (it reports those only through `re_log`).
fn decode_stores(path: &Path) -> (Vec<Chunk>, Vec<Chunk>) {
    use rerun::external::re_log;
    static LOGGING: std::sync::Once = std::sync::Once::new();
    LOGGING.call_once(|| re_log::setup_logging_with_filter("warn"));
    let warnings = re_log::add_log_msg_receiver(re_log::LevelFilter::WARN);
    let bytes = std::fs::read(path).unwrap();
    let mut iter = DecoderApp::decode_eager(bytes.as_slice()).expect("an RRD file");
    let (mut chunks, mut blueprint) = (Vec::new(), Vec::new());
    for msg in iter.by_ref() {
        match msg.expect("decodes") {
            LogMsg::ArrowMsg(store, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
                if store.kind() == rerun::StoreKind::Recording { chunks.push(chunk) } else { blueprint.push(chunk) }
            }
            LogMsg::SetStoreInfo(_) | LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    assert_eq!(iter.num_bytes_processed(), bytes.len() as u64, "the decoder stopped early (corrupt or truncated file)");
    let logged: Vec<String> = warnings
        .try_iter()
        .filter(|m| m.target.starts_with("re_log_encoding") || m.target.starts_with("re_chunk"))
        .map(|m| format!("{}: {}", m.target, m.message))
        .collect();
    assert!(logged.is_empty(), "the decoder warned: {logged:?}");
    (chunks, blueprint)
}

/// The f32 pixels of every DepthImage row of `entity`, by `sigma_deg`.
fn depth_maps(chunks: &[Chunk], entity: &str) -> BTreeMap<i64, Vec<f32>> {
    let buf = rerun::DepthImage::descriptor_buffer().component;
    let mut out = BTreeMap::new();
    for c in chunks.iter().filter(|c| c.entity_path().to_string() == entity) {
        let times = c.timelines()[&rerun::TimelineName::from("sigma_deg")].times_raw().to_vec();
        for (t, bufs) in times.iter().zip(c.iter_slices::<&[u8]>(buf)) {
            let px: Vec<f32> =
                bufs[0].as_slice().chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
            out.insert(*t, px);
        }
    }
    out
}

/// Rounds to 6 significant digits, so that the snapshot is stable across platforms' libm.
fn sig6(x: f64) -> String {
    if x.is_finite() { format!("{:.5e}", x) } else { format!("{x}") }
}

/// A stable, redacted dump: no ids, no byte offsets.
fn dump(chunks: &[Chunk]) -> String {
    let mut entities: BTreeMap<
        String,
        (std::collections::BTreeSet<String>, std::collections::BTreeSet<String>, usize, bool),
    > = BTreeMap::new();
    for c in chunks {
        let e = entities.entry(c.entity_path().to_string()).or_default();
        for d in c.components().component_descriptors() {
            e.0.insert(format!(
                "{} {}",
                d.archetype.map_or("-".to_owned(), |a| a.short_name().to_owned()),
                d.component
            ));
        }
        for t in c.timelines().keys() {
            e.1.insert(t.to_string());
        }
        e.2 += c.num_rows();
        e.3 |= c.is_static();
    }
    let mut s = String::new();
    for (path, (comps, tls, rows, is_static)) in &entities {
        s += &format!("{path}  rows={rows} static={is_static} timelines={tls:?}\n");
        for c in comps {
            s += &format!("    {c}\n");
        }
    }
    for map in ["/maps/alpha_max_deg", "/maps/beta_max_deg", "/maps/alpha_amplification", "/maps/beta_amplification"] {
        for (t, px) in depth_maps(chunks, map) {
            let finite: Vec<f64> = px.iter().filter(|x| x.is_finite()).map(|x| *x as f64).collect();
            let (min, max) = finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
            let mean = finite.iter().sum::<f64>() / finite.len() as f64;
            s += &format!(
                "{map} sigma={t}: {} px, {} finite, min {} max {} mean {}\n",
                px.len(),
                finite.len(),
                sig6(min),
                sig6(max),
                sig6(mean)
            );
        }
    }
    s
}

#[test]
fn recording_snapshot() {
    let (_dir, _, chunks, blueprint_msgs) = recorded();
    assert!(blueprint_msgs > 0, "the recording carries its blueprint");
    insta::assert_snapshot!(dump(&chunks));
}

#[test]
fn map_values_equal_the_engine_output() {
    let (_dir, _, chunks, _) = recorded();
    let params = SweepParams {
        sigmas_deg: vec![0, 120],
        raster: Raster { pixels: 31, theta_max: 90f64.to_radians() },
        eps: 0.02f64.to_radians(),
        mode: WorkingMode::HOME,
        mechanism: rotacc::mechanism::Mechanism::new(rotacc::robot::presets::agile_eye().clone()),
    };
    let alpha = depth_maps(&chunks, "/maps/alpha_max_deg");
    let beta = depth_maps(&chunks, "/maps/beta_max_deg");
    assert_eq!(alpha.keys().copied().collect::<Vec<_>>(), vec![0, 120]);
    for sigma in [0i64, 120] {
        let slice = sweep_slice(&params, sigma, &Grid { samples: 3 }, &|_| {});
        let (ea, eb) = (slice.alpha_max_deg(), slice.beta_max_deg());
        // The center, a pixel on each axis, and every 37th pixel.
        for index in [15 + 15 * 31, 15 + 2 * 31, 28 + 15 * 31].into_iter().chain((0..31 * 31).step_by(37)) {
            assert_eq!(alpha[&sigma][index].to_bits(), ea[index].to_bits(), "alpha pixel {index}");
            assert_eq!(beta[&sigma][index].to_bits(), eb[index].to_bits(), "beta pixel {index}");
        }
        assert!(ea[15 + 15 * 31].is_finite() && ea[0].is_nan());
    }
}

/// Records `extra` `runs` times and checks that the decoded chunk sequences are equal in
/// order, as `rerun rrd compare` without `--unordered` reads them: entity, static or not,
/// timelines and components, chunk by chunk (ids aside).
fn assert_equal_in_order(extra: &[&str], runs: usize) {
    let dir = tempfile::tempdir().unwrap();
    let record = |k: usize| {
        let path = dir.path().join(format!("r{k}.rrd"));
        Command::cargo_bin("rotacc").unwrap().args(extra).args(["-q", "-o", path.to_str().unwrap()]).assert().success();
        decode(&path).0
    };
    let first = record(0);
    assert!(first.len() > 50, "{} chunks", first.len());
    // No wall-clock timeline anywhere.
    assert!(first.iter().all(|c| c.timelines().keys().all(|t| t.as_str() == "sigma_deg")));
    for k in 1..runs {
        let other = record(k);
        assert_eq!(first.len(), other.len(), "run {k} of {extra:?}: chunk count");
        for (n, (x, y)) in first.iter().zip(&other).enumerate() {
            let at = format!("run {k} of {extra:?}, chunk {n}: {} vs {}", x.entity_path(), y.entity_path());
            assert_eq!(x.entity_path(), y.entity_path(), "{at}");
            assert_eq!(x.is_static(), y.is_static(), "{at}");
            assert_eq!(x.timelines(), y.timelines(), "{at}");
            assert_eq!(x.components(), y.components(), "{at}");
        }
    }
}

// Left to Rerun's batcher, an entity's static and temporal rows of one flush come out in an
// order drawn per process, either way half the time: six runs alike by chance have odds of
// 1 in 32.
#[test]
fn equal_parameters_give_equal_recordings_in_order() {
    assert_equal_in_order(&["--pixels", "31"], 6);
    assert_equal_in_order(&[&ARGS[..], &["--method", "grid"]].concat(), 3);
    assert_equal_in_order(&["--pixels", "21", "--sigma", "0,120", "--compare", "--mode", "all"], 3);
}

#[test]
fn the_decode_check_catches_a_truncated_recording() {
    let (dir, path, _, _) = recorded();
    let cut = dir.path().join("cut.rrd");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    assert!(std::panic::catch_unwind(|| decode(&cut)).is_err(), "a truncated file passed the decode check");
}

#[test]
fn certified_recording_has_gap_maps_within_tolerance() {
    let (_dir, _, chunks, _) = recorded_with(&["--method", "certified"]);
    let entities: std::collections::BTreeSet<String> = chunks.iter().map(|c| c.entity_path().to_string()).collect();
    let counts = ["/stats/certified_pixels", "/stats/singular_in_box_pixels", "/stats/unresolved_pixels"];
    for e in ["/maps/alpha_gap", "/maps/beta_gap", "/legend/mask", "/legend/mask_labels"].iter().chain(&counts) {
        assert!(entities.contains(*e), "{e} missing");
    }
    let count = |entity: &str| -> f64 {
        chunks
            .iter()
            .filter(|c| c.entity_path().to_string() == entity)
            .flat_map(|c| {
                c.iter_component::<rerun::components::Scalar>(rerun::Scalars::descriptor_scalars().component)
                    .flat_map(|v| v.to_vec())
                    .collect::<Vec<_>>()
            })
            .map(|s| s.0.0)
            .sum()
    };
    let unresolved = count("/stats/unresolved_pixels");
    for map in ["/maps/alpha_gap", "/maps/beta_gap"] {
        let gaps = depth_maps(&chunks, map);
        assert_eq!(gaps.len(), 2);
        let above = gaps.values().flatten().filter(|g| g.is_finite() && **g > 1e-4 * 1.0001).count();
        // Every finite gap above the tolerance is one of the counted unresolved pixels (a
        // singular-in-box pixel's gap is infinite).
        assert!(above as f64 <= unresolved, "{map}: {above} pixels above tol, {unresolved} unresolved");
        assert!(gaps.values().flatten().filter(|g| g.is_finite()).count() > 1000);
    }
}

#[test]
fn compare_recording_has_the_documented_entities() {
    let (_dir, _, chunks, _) = recorded_with(&["--compare"]);
    let entities: std::collections::BTreeSet<String> = chunks.iter().map(|c| c.entity_path().to_string()).collect();
    let euler: Vec<&String> = entities.iter().filter(|e| e.starts_with("/compare/") && e.contains("euler")).collect();
    assert_eq!(euler.len(), 2 * 3 * 3, "{euler:?}");
    for e in [
        "/compare/rotation_angle_max_deg",
        "/compare/tilt_share",
        "/compare/notes",
        "/compare/pair/difference/alpha_deg",
    ] {
        assert!(entities.contains(e), "{e} missing");
    }
    // The pair seen in the T&T frame equals the main map; the difference map is zero to rounding.
    let main = depth_maps(&chunks, "/maps/alpha_max_deg");
    let tt = depth_maps(&chunks, "/compare/pair/tt_base/alpha_max_deg");
    let diff = depth_maps(&chunks, "/compare/pair/difference/alpha_deg");
    for sigma in [0, 120] {
        for ((m, t), d) in main[&sigma].iter().zip(&tt[&sigma]).zip(&diff[&sigma]) {
            assert_eq!(m.is_finite(), t.is_finite());
            if m.is_finite() {
                assert!((m - t).abs() <= 1e-6 * m, "{m} vs {t}");
                assert!(*d <= 1e-12 * m, "difference {d} at {m}");
            }
        }
    }
}

#[test]
fn all_modes_recording_has_one_map_set_per_mode() {
    let (_dir, _, chunks, _) = recorded_with(&["--mode", "all"]);
    let main = depth_maps(&chunks, "/maps/beta_max_deg");
    for mode in rotacc::robot::WorkingMode::all() {
        let entity = rotacc::record::mode_path(mode, "beta_max_deg").to_string();
        let maps = depth_maps(&chunks, &entity);
        assert_eq!(maps.len(), 2, "{entity}");
        // The same map for every working mode (see src/sweep/symmetry.rs), to f32 rounding.
        for (sigma, px) in &maps {
            for (x, y) in px.iter().zip(&main[sigma]) {
                assert_eq!(x.is_finite(), y.is_finite());
                if x.is_finite() {
                    assert!((x - y).abs() <= 1e-6 * x.abs().max(y.abs()), "{entity}: {x} vs {y}");
                }
            }
        }
    }
    assert!(chunks.iter().any(|c| c.entity_path().to_string() == "/modes/notes"));
}

#[test]
fn recording_snapshot_with_compare_and_all_modes() {
    let (_dir, _, chunks, _) = recorded_with(&["--compare", "--mode", "all"]);
    insta::assert_snapshot!(dump(&chunks));
}

/// The entity paths of the README's table of the recording, as regular expressions: `{a,b}`
/// alternatives, `<label>` any one path part, the leading `/` of the recorded paths (the
/// first column's code spans with a `/` in them, or the properties' `__` root).
fn documented_paths() -> Vec<(String, regex_lite::Regex)> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let section = readme.split("### The recording").nth(1).expect("a recording section");
    let table = section.split("\n\n").find(|p| p.starts_with("| path")).expect("the table");
    let mut out = Vec::new();
    for row in table.lines().filter(|l| l.starts_with("| `")) {
        let cell = row.split('|').nth(1).unwrap();
        for pattern in cell.split('`').skip(1).step_by(2).filter(|p| p.contains('/') || p.starts_with("__")) {
            let mut re = String::from("^/");
            let mut rest = pattern;
            while let Some(c) = rest.chars().next() {
                if let Some(body) = rest.strip_prefix('{') {
                    let end = body.find('}').unwrap();
                    re +=
                        &format!("({})", body[..end].split(',').map(regex_lite::escape).collect::<Vec<_>>().join("|"));
                    rest = &body[end + 1..];
                } else if let Some(body) = rest.strip_prefix("**") {
                    re += ".*";
                    rest = body;
                } else if let Some(body) = rest.strip_prefix("<label>") {
                    re += "[^/]+";
                    rest = body;
                } else {
                    re += &regex_lite::escape(&c.to_string());
                    rest = &rest[c.len_utf8()..];
                }
            }
            out.push((pattern.to_owned(), regex_lite::Regex::new(&(re + "$")).unwrap()));
        }
    }
    out
}

#[test]
fn the_readme_documents_every_entity_and_every_documented_entity_is_logged() {
    // The Agile Eye with everything, another robot (its unreachable pixels), and two designs.
    let (_dir, _, chunks, _) = recorded_with(&["--method", "certified", "--compare", "--mode", "all"]);
    let (_other_dir, _, other, _) = recorded_with(&["--robot", "orbita3d", "--method", "corners"]);
    let (_designs_dir, _, designs, _) =
        recorded_with(&["--robot", "agile-eye", "--robot", "orbita3d", "--method", "corners"]);
    let documented = documented_paths();
    assert!(documented.len() > 30, "only {} documented paths", documented.len());
    let logged: std::collections::BTreeSet<String> =
        chunks.iter().chain(&other).chain(&designs).map(|c| c.entity_path().to_string()).collect();
    for path in &logged {
        assert!(documented.iter().any(|(_, re)| re.is_match(path)), "{path} is logged but not in the README's table");
    }
    for (pattern, re) in &documented {
        assert!(logged.iter().any(|p| re.is_match(p)), "{pattern} is in the README's table but not logged");
    }
}

/// The strings of every `component` row of `entity`, by `sigma_deg`.
fn texts(chunks: &[Chunk], entity: &str, component: rerun::ComponentIdentifier) -> BTreeMap<i64, Vec<String>> {
    let mut out = BTreeMap::new();
    for c in chunks.iter().filter(|c| c.entity_path().to_string() == entity) {
        let times = c.timelines()[&rerun::TimelineName::from("sigma_deg")].times_raw().to_vec();
        for (t, labels) in times.iter().zip(c.iter_component::<rerun::components::Text>(component)) {
            out.insert(*t, labels.iter().map(|l| l.0.to_string()).collect());
        }
    }
    out
}

#[test]
fn the_recording_opens_paused_with_each_slice_named_on_its_maps() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.rrd");
    record_with(&path, &[]);
    let (chunks, blueprint) = decode_stores(&path);
    // The time panel's play state is Paused (1), so the viewer stays on the first slice.
    use rerun::blueprint::components::PlayState;
    let mut states: Vec<u8> = Vec::new();
    for c in &blueprint {
        for d in c.components().component_descriptors() {
            if d.component_type.is_some_and(|t| t.as_str() == "rerun.blueprint.components.PlayState") {
                states.extend(c.iter_component::<PlayState>(d.component).flat_map(|v| v.to_vec()).map(|s| s as u8));
            }
        }
    }
    assert_eq!(states, [rerun::blueprint::components::PlayState::Paused as u8], "play states {states:?}");
    // The recording is named, so that the viewer's list of sources does not say `<unknown>`.
    let name_component = rerun::archetypes::RecordingInfo::descriptor_name().component;
    let names: Vec<String> = chunks
        .iter()
        .filter(|c| c.entity_path() == &rerun::EntityPath::properties())
        .flat_map(|c| {
            c.iter_component::<rerun::components::Name>(name_component).flat_map(|v| v.to_vec()).collect::<Vec<_>>()
        })
        .map(|n| n.to_string())
        .collect();
    assert_eq!(names, ["Agile Eye, ε ±0.02°, grid, 2 slices, σ 0° to 120°"]);
    let titles = texts(&chunks, "/polar/slice", rerun::Points2D::descriptor_labels().component);
    assert_eq!(titles.get(&0).map(Vec::as_slice), Some(["σ = 0°".to_owned()].as_slice()));
    assert_eq!(titles.get(&120).map(Vec::as_slice), Some(["σ = 120°".to_owned()].as_slice()));
}

#[test]
fn the_singular_crosses_are_named_clear_of_the_azimuth_labels() {
    let (_dir, _, chunks, _) = recorded();
    let positions = |entity: &str| -> BTreeMap<i64, Vec<[f32; 2]>> {
        let component = rerun::Points2D::descriptor_positions().component;
        let mut out = BTreeMap::new();
        for c in chunks.iter().filter(|c| c.entity_path().to_string() == entity) {
            let times: Vec<i64> = c
                .timelines()
                .get(&rerun::TimelineName::from("sigma_deg"))
                .map_or(vec![i64::MIN], |t| t.times_raw().to_vec());
            for (t, p) in times.iter().zip(c.iter_component::<rerun::components::Position2D>(component)) {
                out.insert(*t, p.iter().map(|p| [p.x(), p.y()]).collect());
            }
        }
        out
    };
    let names = texts(&chunks, "/singularities/slice/labels", rerun::Points2D::descriptor_labels().component);
    assert_eq!(names[&0], ["C1+", "C2+", "C3+"]);
    let azimuths = &positions("/polar/labels")[&i64::MIN];
    // 31 pixels: a label box is about 3 pixels wide here; the crosses at sigma = 0 lie at
    // tilts of about 70 deg, next to the azimuth labels at 84 deg.
    for (t, labels) in positions("/singularities/slice/labels") {
        for p in labels {
            let nearest = azimuths.iter().map(|a| (a[0] - p[0]).hypot(a[1] - p[1])).fold(f32::INFINITY, f32::min);
            assert!(nearest > 2.0, "sigma {t}: a cross's name at {p:?} is {nearest} from an azimuth label");
        }
    }
}

#[test]
fn the_largest_errors_are_also_plotted_as_log10() {
    let (_dir, _, chunks, _) = recorded();
    let series = |entity: &str| -> Vec<f64> {
        let component = rerun::Scalars::descriptor_scalars().component;
        chunks
            .iter()
            .filter(|c| c.entity_path().to_string() == entity)
            .flat_map(|c| {
                c.iter_component::<rerun::components::Scalar>(component).flat_map(|v| v.to_vec()).collect::<Vec<_>>()
            })
            .map(|s| s.0.0)
            .collect()
    };
    for m in ["alpha", "beta"] {
        let (max, log) = (series(&format!("/stats/{m}_max_deg/max")), series(&format!("/stats/{m}_max_deg/log10_max")));
        assert_eq!(max.len(), 2);
        assert_eq!(log, max.iter().map(|x| x.log10()).collect::<Vec<_>>());
    }
}

#[test]
fn designs_side_by_side_each_have_their_subtree() {
    let (_dir, _, chunks, _) = recorded_with(&["--robot", "agile-eye", "--robot", "orbita3d", "--method", "corners"]);
    let logged: std::collections::BTreeSet<String> = chunks.iter().map(|c| c.entity_path().to_string()).collect();
    for design in ["agile-eye", "orbita3d"] {
        for entity in
            ["maps/alpha_max_deg", "maps/mask", "robot/nominal/platform", "home/robot/platform", "notes/slice"]
        {
            let path = format!("/designs/{design}/{entity}");
            assert!(logged.contains(&path), "{path} not logged");
        }
    }
    // Only the other robot has its own singularity curves; only the Agile Eye its closed forms.
    assert!(logged.contains("/designs/orbita3d/singularities/slice/serial"));
    assert!(logged.contains("/designs/agile-eye/singularities/tt_space/curves"));
    // Nothing of one design at the root; the shared frame and legend are there.
    assert!(!logged.iter().any(|p| p.starts_with("/maps/") || p.starts_with("/robot/")), "{logged:?}");
    assert!(logged.contains("/polar/rings") && logged.contains("/legend/gradient"));
}

#[test]
fn a_measurements_recording_holds_its_samples() {
    // The example file, recorded: the pair per sample on the timeline `sample`, equal to the
    // per-sample output; every sample on the bullseye at radius alpha; the axes per sample.
    let dir = tempfile::tempdir().unwrap();
    let (path, rows) = (dir.path().join("m.rrd"), dir.path().join("m.csv"));
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/measure_example.csv");
    Command::cargo_bin("rotacc")
        .unwrap()
        .args(["measure", example, "--euler", "intrinsic-zyx", "--register", "base+tool", "-q", "-o"])
        .arg(&path)
        .arg("--per-sample")
        .arg(&rows)
        .assert()
        .success();
    let (chunks, blueprint) = decode_stores(&path);
    assert!(!blueprint.is_empty());
    let series = |entity: &str| -> BTreeMap<i64, f64> {
        let mut out = BTreeMap::new();
        for c in chunks.iter().filter(|c| c.entity_path().to_string() == entity) {
            let Some(times) = c.timelines().get(&rerun::TimelineName::from("sample")) else { continue };
            let values = c.iter_component::<rerun::components::Scalar>(rerun::Scalars::descriptor_scalars().component);
            for (t, v) in times.times_raw().iter().zip(values) {
                out.insert(*t, v[0].0.0);
            }
        }
        out
    };
    let alpha = series("/series/alpha_deg");
    let expected: Vec<f64> = std::fs::read_to_string(&rows)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(8).unwrap().parse().unwrap())
        .collect();
    assert_eq!(alpha.len(), 24);
    for (k, a) in expected.iter().enumerate() {
        assert!((alpha[&(k as i64)] - a).abs() <= 1e-6 * a, "sample {k}: {} against {a}", alpha[&(k as i64)]);
    }
    assert_eq!(series("/series/beta_deg").len(), 24);
    let points: Vec<[f32; 2]> = chunks
        .iter()
        .filter(|c| c.entity_path().to_string() == "/bullseye/samples")
        .flat_map(|c| {
            c.iter_component::<rerun::components::Position2D>(rerun::Points2D::descriptor_positions().component)
                .flat_map(|p| p.iter().map(|p| [p.x(), p.y()]).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(points.len(), 24);
    for (p, a) in points.iter().zip(&expected) {
        assert!((f64::from(p[0].hypot(p[1])) - a).abs() < 1e-5 * a.max(1e-3), "{p:?} at radius {a}");
    }
    let rows_of = |entity: &str| {
        chunks.iter().filter(|c| c.entity_path().to_string() == entity).map(|c| c.num_rows()).sum::<usize>()
    };
    assert_eq!((rows_of("/axes/nominal"), rows_of("/axes/measured")), (24, 24));
    assert_eq!(rows_of("/notes"), 1);
}
