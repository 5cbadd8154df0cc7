//! The blueprint: how the viewer lays out the recording's views.

use super::TIMELINE;
use super::maps::mode_path;
use crate::euler::Convention;
use crate::robot::WorkingMode;
use rerun::blueprint::components::PlayState;
use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial2DView, Spatial3DView, Tabs, TextDocumentView, TimePanel,
    TimeSeriesView, Vertical,
};

/// What the recording holds beyond the main maps, and so which tabs the layout has.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Contents {
    /// The gap maps of a certifying method.
    pub gaps: bool,
    /// The comparison (`--compare`).
    pub compare: bool,
    /// One map set per working mode (`--mode all`).
    pub modes: bool,
    /// The robot is another than the Agile Eye: its own name.
    pub other_robot: bool,
    /// Several designs side by side: their names and subtrees (`designs/<name>`), in order.
    pub designs: Vec<(String, String)>,
    /// A measurement (`rotacc measure`) rather than a sweep: its own layout.
    pub measure: bool,
}

fn map_view(name: &str, map: &str) -> Spatial2DView {
    overlay_view(name, &format!("/maps/{map}"), true)
}

/// A 2D view of one map with the polar frame, the mask and the singularities over it, and
/// the colour legend where the map uses the shared degree scale.
fn overlay_view(name: &str, entity: &str, legend: bool) -> Spatial2DView {
    let mut contents = vec![
        format!("+ {entity}"),
        "+ /maps/mask".to_owned(),
        "+ /polar/**".to_owned(),
        "+ /singularities/slice/**".to_owned(),
    ];
    if legend {
        contents.push("+ /legend/**".to_owned());
    }
    Spatial2DView::new(name).with_origin("/").with_contents(contents)
}

/// One tab with the alpha and beta maps of the eight working modes, and the note.
fn modes_tab() -> ContainerLike {
    let mut views: Vec<ContainerLike> = Vec::new();
    for (m, greek) in [("alpha_max_deg", "α"), ("beta_max_deg", "β")] {
        for mode in WorkingMode::all() {
            views
                .push(overlay_view(&format!("{greek} max, mode {mode}"), &mode_path(mode, m).to_string(), true).into());
        }
    }
    views.push(TextDocumentView::new("What the working modes show").with_origin("/modes/notes").into());
    rerun::blueprint::Grid::new(views).with_grid_columns(4).with_name("Working modes").into()
}

/// The comparison's tabs: one grid per Euler convention (angles by row; robot frame, T&T
/// frame and their difference by column), and one for the pair and the single angle.
fn compare_tabs() -> Vec<ContainerLike> {
    let mut tabs: Vec<ContainerLike> = Vec::new();
    for conv in Convention::ALL {
        let mut views: Vec<ContainerLike> = Vec::new();
        for a in 1..=3 {
            for (frame, label) in
                [("robot_base", "robot base frame"), ("tt_base", "T&T base frame"), ("difference", "|difference|")]
            {
                let path = format!("/compare/euler_{}/{frame}/angle{a}_deg", conv.name());
                views.push(
                    overlay_view(&format!("{} angle {a} error, {label}", conv.name().to_uppercase()), &path, true)
                        .into(),
                );
            }
        }
        tabs.push(
            rerun::blueprint::Grid::new(views)
                .with_grid_columns(3)
                .with_name(format!("{} Euler errors in two frames", conv.name().to_uppercase()))
                .into(),
        );
    }
    let mut views: Vec<ContainerLike> = Vec::new();
    for (m, greek) in [("alpha", "α"), ("beta", "β")] {
        views.push(map_view(&format!("{greek} max, robot base frame"), &format!("{m}_max_deg")).into());
        views.push(
            overlay_view(&format!("{greek} max, T&T base frame"), &format!("/compare/pair/tt_base/{m}_max_deg"), true)
                .into(),
        );
        views.push(
            overlay_view(&format!("{greek} |difference| (zero)"), &format!("/compare/pair/difference/{m}_deg"), true)
                .into(),
        );
    }
    views.push(overlay_view("single rotation angle max (deg)", "/compare/rotation_angle_max_deg", true).into());
    views.push(overlay_view("tilt share α²/(α²+β²) (0 to 1)", "/compare/tilt_share", false).into());
    views.push(TextDocumentView::new("What the comparison shows").with_origin("/compare/notes").into());
    tabs.push(
        rerun::blueprint::Grid::new(views).with_grid_columns(3).with_name("Error pair vs frames, single angle").into(),
    );
    tabs
}

/// One map's tabs: its value, amplification and argmax (and certified gap) views.
fn map_tabs(m: &str, greek: &str, with_gaps: bool) -> Tabs {
    let argmax_view = Spatial2DView::new(format!("{greek} argmax in the box")).with_origin("/").with_contents([
        format!("+ /maps/argmax/{m}"),
        "+ /polar/**".to_owned(),
        "+ /singularities/slice/**".to_owned(),
    ]);
    let mut views = vec![
        map_view(&format!("{greek} max (deg)"), &format!("{m}_max_deg")).into(),
        map_view(&format!("{greek} amplification ({greek} max / ε)"), &format!("{m}_amplification")).into(),
        argmax_view.into(),
    ];
    if with_gaps {
        views.push(map_view(&format!("{greek} certified gap (upper − lower) / lower"), &format!("{m}_gap")).into());
    }
    Tabs::new(views)
}

/// The column beside the maps: the robot, the T&T singularity space, the statistics, the notes.
fn side_column(other_robot: bool) -> Vertical {
    let name = if other_robot { "The robot" } else { "Agile Eye" };
    let robot = Tabs::new([
        Spatial3DView::new(format!("{name} at the slice's worst α")).with_origin("/robot").into(),
        Spatial3DView::new(format!("{name} at home")).with_origin("/home").into(),
    ]);
    let singularities =
        Spatial3DView::new("Singularities in T&T space (θcosφ, θsinφ, σ) deg").with_origin("/singularities/tt_space");
    let mut counts = vec!["+ /stats/singular_pixels", "+ /stats/singular_in_box_pixels", "+ /stats/unresolved_pixels"];
    if other_robot {
        counts.push("+ /stats/unreachable_pixels");
    }
    let stats = Tabs::new([
        // The largest errors span three decades from slice to slice (next to singularities
        // and far from them): on a log axis, which Rerun's plots lack, as log10 values.
        TimeSeriesView::new("Largest errors over σ (log10 deg)")
            .with_origin("/stats")
            .with_contents(["+ /stats/alpha_max_deg/log10_max", "+ /stats/beta_max_deg/log10_max"])
            .into(),
        TimeSeriesView::new("Mean errors over σ (deg)")
            .with_origin("/stats")
            .with_contents(["+ /stats/alpha_max_deg/mean", "+ /stats/beta_max_deg/mean"])
            .into(),
        TimeSeriesView::new("Largest errors over σ (deg)")
            .with_origin("/stats")
            .with_contents(["+ /stats/alpha_max_deg/max", "+ /stats/beta_max_deg/max"])
            .into(),
        TimeSeriesView::new("Pixel counts over σ").with_origin("/stats").with_contents(counts).into(),
    ]);
    let notes = Tabs::new([
        TextDocumentView::new("This slice").with_origin("/notes/slice").into(),
        TextDocumentView::new("About").with_origin("/notes/about").into(),
    ]);
    Vertical::new([robot.into(), singularities.into(), stats.into(), notes.into()])
}

/// The layout: alpha and beta maps (with tabs for amplification and argmax), the robot,
/// the T&T singularity space, the statistics and the notes; the comparison and the working
/// modes in tabs of their own.
pub fn blueprint(contents: &Contents) -> Blueprint {
    if contents.measure {
        return measure_blueprint();
    }
    if contents.designs.len() > 1 {
        return designs_blueprint(&contents.designs);
    }
    let (alpha, beta) = (map_tabs("alpha", "α", contents.gaps), map_tabs("beta", "β", contents.gaps));
    let main = Horizontal::new([alpha.into(), beta.into(), side_column(contents.other_robot).into()])
        .with_column_shares([1.0f32, 1.0, 0.8]);
    let root: ContainerLike = if contents.compare || contents.modes {
        let mut tabs = vec![main.with_name("Accuracy maps").into()];
        if contents.compare {
            tabs.extend(compare_tabs());
        }
        if contents.modes {
            tabs.push(modes_tab());
        }
        Tabs::new(tabs).into()
    } else {
        main.into()
    };
    // Paused: the viewer opens on the first slice instead of playing through to the last.
    let time = TimePanel::new().with_timeline(TIMELINE).with_play_state(PlayState::Paused);
    Blueprint::new(root).with_auto_views(false).with_time_panel(time)
}

/// The layout of several designs side by side: a column per design with its alpha and beta
/// maps (one colour scale for all), and a column of the robots, their singularities in T&T
/// space, the statistics of every design over sigma and the notes.
fn designs_blueprint(designs: &[(String, String)]) -> Blueprint {
    let view = |name: &str, scope: &str, map: &str| {
        let contents = vec![
            format!("+ /{scope}/maps/{map}"),
            format!("+ /{scope}/maps/mask"),
            "+ /polar/**".to_owned(),
            format!("+ /{scope}/polar/**"),
            format!("+ /{scope}/singularities/slice/**"),
            "+ /legend/**".to_owned(),
        ];
        Spatial2DView::new(name.to_owned()).with_origin("/").with_contents(contents)
    };
    let mut columns: Vec<ContainerLike> = designs
        .iter()
        .map(|(name, scope)| {
            Vertical::new([
                view(&format!("{name}: α max (deg)"), scope, "alpha_max_deg").into(),
                view(&format!("{name}: β max (deg)"), scope, "beta_max_deg").into(),
            ])
            .into()
        })
        .collect();
    let robots = Tabs::new(designs.iter().map(|(name, scope)| {
        Spatial3DView::new(format!("{name} at the slice's worst α")).with_origin(format!("/{scope}/robot")).into()
    }));
    let tt = Tabs::new(designs.iter().map(|(name, scope)| {
        Spatial3DView::new(format!("{name}: singularities in T&T space"))
            .with_origin(format!("/{scope}/singularities/tt_space"))
            .into()
    }));
    let series = |what: &str| designs.iter().map(|(_, scope)| format!("+ /{scope}/stats/{what}")).collect::<Vec<_>>();
    let stats = Tabs::new([
        TimeSeriesView::new("Largest errors over σ (deg)")
            .with_origin("/")
            .with_contents(
                series("alpha_max_deg/max").into_iter().chain(series("beta_max_deg/max")).collect::<Vec<_>>(),
            )
            .into(),
        TimeSeriesView::new("Mean errors over σ (deg)")
            .with_origin("/")
            .with_contents(
                series("alpha_max_deg/mean").into_iter().chain(series("beta_max_deg/mean")).collect::<Vec<_>>(),
            )
            .into(),
    ]);
    let mut notes: Vec<ContainerLike> = designs
        .iter()
        .map(|(name, scope)| {
            TextDocumentView::new(format!("{name}: this slice")).with_origin(format!("/{scope}/notes/slice")).into()
        })
        .collect();
    notes.push(TextDocumentView::new("About").with_origin("/notes/about").into());
    let side = Vertical::new([robots.into(), tt.into(), stats.into(), Tabs::new(notes).into()]);
    columns.push(side.into());
    let mut shares = vec![1.0f32; designs.len()];
    shares.push(0.8);
    let root = Horizontal::new(columns).with_column_shares(shares);
    let time = TimePanel::new().with_timeline(TIMELINE).with_play_state(PlayState::Paused);
    Blueprint::new(root).with_auto_views(false).with_time_panel(time)
}

/// The layout of a measurement: the pair and its envelope over the samples, the bullseye of
/// where the axis went, the nominal and measured axes in 3D, and the notes.
fn measure_blueprint() -> Blueprint {
    let series = TimeSeriesView::new("α, β and the envelope (deg) per sample").with_origin("/series");
    let bullseye =
        Spatial2DView::new("Where the axis went: direction of the tilt, at radius α (deg)").with_origin("/bullseye");
    let axes = Spatial3DView::new("Nominal (blue) and measured (orange) axes").with_origin("/axes");
    let notes = TextDocumentView::new("Statistics and registration").with_origin("/notes");
    let left = Vertical::new([series.into(), axes.into()]);
    let right = Vertical::new([bullseye.into(), notes.into()]);
    let root = Horizontal::new([left.into(), right.into()]);
    let time = TimePanel::new().with_timeline(super::SAMPLE_TIMELINE).with_play_state(PlayState::Paused);
    Blueprint::new(root).with_auto_views(false).with_time_panel(time)
}
