//! Scenario, study, station and exercise configuration files with bad fields.

use super::files::ur5e_urdf;
use super::{case, Case, GOOD_SCENARIO};

/// Scenario files: each line replaces or adds to a small good scenario.
pub(super) fn scenario_cases() -> Vec<Case> {
    let bad: Vec<(&str, &str, &str)> = vec![
        (
            "grid x too long",
            "[grid]\nx = [-1.5, 0, 1.5]\ny = [0, 1]\nstep = 0.1\n",
            "list of 2",
        ),
        (
            "grid y too short",
            "[grid]\nx = [-1.5, 1.5]\ny = [0]\nstep = 0.1\n",
            "list of 2",
        ),
        ("grid step zero", "[grid]\nstep = 0\n", "grid.step"),
        ("grid step negative", "[grid]\nstep = -0.1\n", "grid.step"),
        ("grid step nan", "[grid]\nstep = nan\n", "grid.step"),
        ("grid step inf", "[grid]\nstep = inf\n", "grid.step"),
        ("grid step tiny", "[grid]\nstep = 1e-300\n", "grid"),
        (
            "grid step huge grid",
            "[grid]\nx = [-100, 100]\ny = [-100, 100]\nstep = 0.01\n",
            "grid",
        ),
        ("grid reversed", "[grid]\nx = [1.5, -1.5]\n", "grid.x"),
        ("grid x nan", "[grid]\nx = [nan, 1.5]\n", "grid.x"),
        ("grid x text", "[grid]\nx = [\"a\", 1.5]\n", "line"),
        ("unknown field", "colour = \"red\"\n", "colour"),
        ("unknown section", "[robots]\npreset = \"ur5e\"\n", "robots"),
        ("height too small", "[patient]\nheight = 0.3\n", "height"),
        ("height nan", "[patient]\nheight = nan\n", "height"),
        ("height text", "[patient]\nheight = \"tall\"\n", "line"),
        (
            "arm lengths too long",
            "[patient]\narm_lengths = [0.3, 0.25, 0.2, 0.1]\n",
            "list of 3",
        ),
        (
            "arm lengths negative",
            "[patient]\narm_lengths = [-0.3, 0.25, 0.2]\n",
            "arm length",
        ),
        (
            "arm lengths zero",
            "[patient]\narm_lengths = [0.3, 0, 0.2]\n",
            "forearm",
        ),
        (
            "arm lengths huge",
            "[patient]\narm_lengths = [3, 0.25, 0.2]\n",
            "arm length",
        ),
        ("side unknown", "[patient]\nside = \"both\"\n", "both"),
        ("robot unknown", "[robot]\npreset = \"ur99\"\n", "ur99"),
        (
            "policy unknown",
            "[station]\nik_policy = \"fast\"\n",
            "fast",
        ),
        (
            "convention unknown",
            "[station]\nconvention = \"mine\"\n",
            "mine",
        ),
        (
            "closure tolerance zero",
            "[station]\nclosure_tolerance_m = 0\n",
            "closure_tolerance_m",
        ),
        (
            "closure tolerance huge",
            "[station]\nclosure_tolerance_m = 1e300\n",
            "closure_tolerance_m",
        ),
        (
            "closure tolerance nan",
            "[station]\nclosure_tolerance_m = nan\n",
            "closure_tolerance_m",
        ),
        (
            "human_q missing",
            "[station]\nhuman_q = \"absent.csv\"\n",
            "absent.csv",
        ),
        (
            "human_q is a folder",
            "[station]\nhuman_q = \"notes\"\n",
            "notes",
        ),
        (
            "human_q is a fifo",
            "[station]\nhuman_q = \"fifo\"\n",
            "fifo",
        ),
        (
            "plane without height",
            "[[plane]]\nname = \"I\"\n",
            "plane[0]",
        ),
        (
            "plane both heights",
            "[[plane]]\nname = \"I\"\nz = 0\nz_arm_lengths = -1\n",
            "plane[0]",
        ),
        (
            "plane nan",
            "[[plane]]\nname = \"I\"\nz = nan\n",
            "plane[0]",
        ),
        (
            "plane names twice",
            "[[plane]]\nname = \"I\"\nz = 0\n[[plane]]\nname = \"I\"\nz = -0.2\n",
            "twice",
        ),
        ("planes empty", "plane = []\n", "plane"),
        (
            "exclusion reversed",
            "[[exclusion]]\nx = [1, -1]\n",
            "exclusion[0].x",
        ),
        (
            "exclusion nan",
            "[[exclusion]]\ny = [nan, 1]\n",
            "exclusion[0].y",
        ),
        (
            "exclusion too long",
            "[[exclusion]]\nz = [0, 1, 2]\n",
            "list of 2",
        ),
        (
            "objective unknown",
            "[[objectives]]\nkind = \"speed\"\n",
            "objectives[0].kind",
        ),
        (
            "objective weight missing",
            "[[objectives]]\nkind = \"weighted\"\n",
            "weight",
        ),
        (
            "objective weight out of range",
            "[[objectives]]\nkind = \"weighted\"\nweight = 2\n",
            "weight",
        ),
        (
            "objective weight on velocity",
            "[[objectives]]\nkind = \"velocity\"\nweight = 0.5\n",
            "weight",
        ),
        ("objectives empty", "objectives = []\n", "objectives"),
        (
            "refine starts zero",
            "[refine]\nstarts = 0\n",
            "refine.starts",
        ),
        (
            "refine starts huge",
            "[refine]\nstarts = 1000000000\n",
            "refine.starts",
        ),
        ("refine starts negative", "[refine]\nstarts = -1\n", "line"),
        (
            "refine tolerance inf",
            "[refine]\nx_tolerance = inf\n",
            "refine.x_tolerance",
        ),
        (
            "refine tolerance zero",
            "[refine]\nf_tolerance = 0\n",
            "refine.f_tolerance",
        ),
        (
            "refine iterations zero",
            "[refine]\nmax_iterations = 0\n",
            "refine.max_iterations",
        ),
        (
            "refine evaluations huge",
            "[refine]\nmax_evaluations = 100000000000\n",
            "refine.max_evaluations",
        ),
        (
            "refine bounds nan",
            "[refine]\nbounds = { x = [nan, 1] }\n",
            "refine.bounds.x",
        ),
        (
            "refine bounds reversed",
            "[refine]\nbounds = { y = [1, -1] }\n",
            "refine.bounds.y",
        ),
        (
            "obstacle negative size",
            "[[obstacle]]\nname = \"desk\"\nkind = \"box\"\nsize = [1.0, -0.5, 0.04]\n",
            "obstacle[0] ('desk').size",
        ),
        (
            "obstacle zero-size box",
            "[[obstacle]]\nname = \"desk\"\nkind = \"box\"\nsize = [1.0, 0.0, 0.04]\n",
            "obstacle[0] ('desk').size",
        ),
        (
            "obstacle nan radius",
            "[[obstacle]]\nname = \"post\"\nkind = \"sphere\"\nradius = nan\n",
            "obstacle[0] ('post').radius",
        ),
        (
            "obstacle unknown kind",
            "[[obstacle]]\nname = \"cone\"\nkind = \"cone\"\nradius = 0.1\n",
            "obstacle[0] ('cone').kind",
        ),
        (
            "obstacle missing length",
            "[[obstacle]]\nname = \"leg\"\nkind = \"cylinder\"\nradius = 0.1\n",
            "obstacle[0] ('leg').length",
        ),
        (
            "obstacle foreign field",
            "[[obstacle]]\nname = \"b\"\nkind = \"sphere\"\nradius = 0.1\nsize = [1, 1, 1]\n",
            "obstacle[0] ('b').size",
        ),
        (
            "obstacle misspelt field",
            "[[obstacle]]\nname = \"b\"\nkind = \"sphere\"\nradus = 0.1\n",
            "radus",
        ),
        (
            "obstacle bad frame",
            "[[obstacle]]\nname = \"b\"\nkind = \"sphere\"\nradius = 0.1\nframe = \"robot\"\n",
            "obstacle[0] ('b').frame",
        ),
        (
            "clearance negative",
            "[station]\ncollision = \"check\"\nclearance_m = -0.01\n",
            "station.clearance_m",
        ),
        (
            "collision mode unknown",
            "[station]\ncollision = \"maybe\"\n",
            "line 7, column 13: unknown variant `maybe`, expected `off` or `check`",
        ),
        (
            "handle too long",
            "[robot]\nhandle_length_m = 2.0\n",
            "robot.handle_length_m",
        ),
        (
            "urdf without its links",
            "[robot]\nurdf = \"r.urdf\"\n",
            "root_link",
        ),
        (
            "urdf missing",
            "[robot]\nurdf = \"gone.urdf\"\nroot_link = \"a\"\ntip_link = \"b\"\n",
            "gone.urdf",
        ),
        ("not toml", "this is not toml\n", "line 6"),
        ("unclosed list", "[grid]\nx = [\n", "line"),
        ("binary", "\u{0}\u{1}\u{2}garbage", "line"),
    ];
    let mut cases = Vec::new();
    let many_planes = (0..2000)
        .map(|k| format!("[[plane]]\nname = \"p{k}\"\nz = {}\n", k as f64 * 1e-4))
        .collect::<String>();
    // Work bounded as a whole, not only per plane: refused at once, naming the file.
    cases.push(
        case(
            "scenario: 2000 planes",
            &["optimise", "s.toml"],
            2,
            "s.toml: plane: 2000 planes",
        )
        .with("s.toml", format!("name = \"many\"\n{many_planes}")),
    );
    for (name, text, needle) in bad {
        let body = if text.starts_with("[grid]") || text.starts_with("name") {
            text.to_string()
        } else {
            format!("{GOOD_SCENARIO}{text}")
        };
        cases.push(
            case(
                &format!("scenario: {name}"),
                &["optimise", "s.toml"],
                2,
                needle,
            )
            .with("s.toml", body),
        );
    }
    // Obstacle files of `map` and `place`.
    for (name, text, needle) in [
        (
            "negative box",
            "[[obstacle]]\nname = \"wall\"\nkind = \"box\"\nsize = [0.1, -1, 1]\n",
            "o.toml: obstacle[0] ('wall').size",
        ),
        (
            "frame given",
            "[[obstacle]]\nname = \"wall\"\nkind = \"sphere\"\nradius = 0.1\nframe = \"patient\"\n",
            "o.toml: obstacle[0] ('wall').frame",
        ),
        ("unknown field", "clearance = 0.1\n", "o.toml: line 1"),
        ("margin nan", "clearance_m = nan\n", "clearance_m"),
    ] {
        cases.push(
            case(
                &format!("obstacles file: {name}"),
                &["map", "--step", "0.3", "--obstacles", "o.toml"],
                2,
                needle,
            )
            .with("o.toml", text),
        );
    }
    // A URDF robot whose collision mesh is missing: the URDF file, the link and the mesh named.
    let mesh_urdf = ur5e_urdf().replacen(
        "<link name=\"base_link\"/>",
        "<link name=\"base_link\"><collision><geometry><mesh filename=\"meshes/base.stl\"/></geometry></collision></link>",
        1,
    );
    cases.push(
        case(
            "scenario: urdf mesh missing",
            &["optimise", "s.toml"],
            2,
            "r.urdf: link 'base_link' collision 0: mesh 'meshes/base.stl'",
        )
        .with(
            "s.toml",
            format!("{GOOD_SCENARIO}[robot]\nurdf = \"r.urdf\"\nroot_link = \"base_link\"\ntip_link = \"tool0\"\n[station]\ncollision = \"check\"\n"),
        )
        .with("r.urdf", mesh_urdf),
    );
    cases.push(
        case("scenario: not UTF-8", &["optimise", "s.toml"], 2, "UTF-8")
            .with("s.toml", vec![0xff, 0xfe, 0x00, 0x41]),
    );
    cases.push(case(
        "scenario: missing",
        &["optimise", "absent.toml"],
        2,
        "absent.toml",
    ));
    cases.push(case(
        "scenario: a folder",
        &["optimise", "notes"],
        2,
        "notes",
    ));
    cases.push(case("scenario: a fifo", &["optimise", "fifo"], 2, "fifo"));
    cases.push(case(
        "scenario: a device",
        &["optimise", "/dev/zero"],
        2,
        "/dev/zero",
    ));
    cases
}

/// Exercise configurations.
pub(super) fn config_cases() -> Vec<Case> {
    let bad: Vec<(&str, &str, &str)> = vec![
        ("mass too light (unstable)", "mass_kg = 0.05\n", "mass_kg"),
        ("mass zero", "mass_kg = 0\n", "mass_kg"),
        ("mass negative", "mass_kg = -1\n", "mass_kg"),
        (
            "damping nan",
            "damping_n_s_per_m = nan\n",
            "damping_n_s_per_m",
        ),
        (
            "stiffness unstable",
            "k_max_n_per_m = 1e9\n",
            "k_max_n_per_m",
        ),
        ("rate huge", "rate_hz = 1e9\n", "rate_hz"),
        ("rate tiny", "rate_hz = 1\n", "rate_hz"),
        ("rate inf", "rate_hz = inf\n", "rate_hz"),
        (
            "return duration huge",
            "return_duration_s = 1e300\n",
            "return_duration_s",
        ),
        ("guided time huge", "max_guided_s = 1e9\n", "max_guided_s"),
        (
            "repetitions huge",
            "repetitions = 1000000000\n",
            "repetitions",
        ),
        ("repetitions zero", "repetitions = 0\n", "repetitions"),
        ("repetitions negative", "repetitions = -3\n", "line"),
        (
            "repetitions × time too long",
            "repetitions = 1000\nmax_guided_s = 3600\nrate_hz = 10000\n",
            "repetitions",
        ),
        (
            "start too long",
            "start = [0.4, -0.15, 0.2, 9]\n",
            "list of 3",
        ),
        ("target too short", "target = [0.4, 0.15]\n", "list of 3"),
        ("start nan", "start = [nan, 0, 0]\n", "start"),
        (
            "target equals start",
            "start = [0, 0, 0]\ntarget = [0, 0, 0]\n",
            "target",
        ),
        (
            "arrival tolerance beyond the line",
            "arrival_tolerance_m = 0.5\n",
            "arrival_tolerance_m",
        ),
        ("gain negative", "gain = -0.5\n", "gain"),
        (
            "setup negative",
            "setup_relaxed_s = -5\n",
            "setup_relaxed_s",
        ),
        ("setup push nan", "setup_push_s = nan\n", "setup_push_s"),
        ("setup too long", "setup_push_s = 1e6\n", "setup_push_s"),
        ("sigma zero", "sigma = 0\n", "sigma"),
        ("saturation inf", "saturation_n = inf\n", "saturation_n"),
        ("mode unknown", "mode = \"extreme\"\n", "extreme"),
        ("unknown field", "colour = 1\n", "colour"),
        ("not toml", "= = =\n", "line"),
    ];
    let mut cases = Vec::new();
    for (name, text, needle) in bad {
        cases.push(
            case(
                &format!("config: {name}"),
                &[
                    "simulate",
                    "--config",
                    "c.toml",
                    "--reps",
                    "1",
                    "--out",
                    "keep.mcap",
                ],
                2,
                needle,
            )
            .with("c.toml", text),
        );
    }
    // The same configurations also fail a cohort before anything is written.
    for (name, text, needle) in [
        ("mass too light (unstable)", "mass_kg = 0.05\n", "mass_kg"),
        ("rate huge", "rate_hz = 1e9\n", "rate_hz"),
    ] {
        cases.push(
            case(
                &format!("cohort config: {name}"),
                &[
                    "simulate", "--cohort", "2", "--reps", "1", "--config", "c.toml", "--out",
                    "cohort",
                ],
                2,
                needle,
            )
            .with("c.toml", text),
        );
    }
    cases.push(case(
        "config: missing",
        &["simulate", "--config", "absent.toml", "--out", "x.mcap"],
        2,
        "absent.toml",
    ));
    cases
}
