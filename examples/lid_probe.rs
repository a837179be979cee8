//! Where the eyelid points lie, per synthesis case (`docs/synthesis-eval.md`, "The eyelids"):
//! the avatar's own lid points (the oracle), the iris model's lid points and the refined ones,
//! each against a neutral render at the case's own placement, read through a registration as
//! the FAPs read them, and the iris (its top and bottom against the lid points). Image pixels,
//! y down; eye L is the subject's left (FAPs 19 / 21), R the right (20 / 22).
//!
//! `cargo run --release --example lid_probe -- AVATAR [SET|-] [MODE]`, MODE one of:
//! - none: the table, then each lid through the avatar's true rigid map and its edges'
//!   shifts (shift, correlation);
//! - a case name: luma profiles down each eye's middle, neutral and case, lids marked;
//! - `sweep`: lid FAPs by edge settings through the true map (driven within, spurious);
//! - `eval`: the closed loop (`fba eval-synthesis`) with a few lid settings.

use std::path::PathBuf;

use fba::cli::limits::InputLimits;
use fba::cli::play::{load_avatar, load_textures};
use fba::estimate::contour::{contour_shift, contour_shift_with, ContourOptions, EdgeChoice};
use fba::estimate::refine::{Grey, RefineOptions};
use fba::estimate::register::register;
use fba::estimate::sequence::{photo_points, Refiner};
use fba::estimate::{Estimator, EstimatorOptions, FeaturePoints};
use fba::fap::tables::fp;
use fba::synthesis_eval::oracle::Oracle;
use fba::synthesis_eval::scene::render_case;
use fba::synthesis_eval::{set, Case, EvalOptions};
use glam::Affine2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(args.next().unwrap_or_else(|| "samples/avatar.wrl".into()));
    let cases = match args.next().filter(|p| p != "-") {
        Some(p) => set::read(std::path::Path::new(&p))?,
        None => set::builtin(),
    };
    let avatar = load_avatar(&path, &InputLimits::default().vrml)?;
    let mut opts = EvalOptions::default();
    opts.play.textures = load_textures(&avatar, &path);
    let est = Estimator::new(EstimatorOptions::default())?;
    let oracle = Oracle::new(&avatar);
    let mode = args.next();
    if mode.as_deref() == Some("eval") {
        return variants(&avatar, &path, &est, &opts, &cases);
    }
    if mode.as_deref() == Some("sweep") {
        return sweep(&avatar, &est, &oracle, &opts, &cases);
    }
    if let Some(name) = mode {
        return profiles(&avatar, &est, &oracle, &opts, &cases, &name);
    }
    println!("case eye | oracle dU dL | iris dU dL | refined dL | units: oracle U L, iris U L, refined L | iris top-U bottom-L (neutral) dcy");
    let mut extra = Vec::new();
    for case in &cases {
        let neutral_case = Case { name: "n".into(), faps: Vec::new(), ..case.clone() };
        let on = oracle.case_points(&avatar, &neutral_case, opts.side, &opts.play)?;
        let oc = oracle.case_points(&avatar, case, opts.side, &opts.play)?;
        let ni = render_case(&avatar, &neutral_case, opts.side, &opts.play)?;
        let ci = render_case(&avatar, case, opts.side, &opts.play)?;
        let nl = photo_points(&est, "n", &ni, &est.locate(&ni, None)?);
        let cl = photo_points(&est, "c", &ci, &est.locate(&ci, None)?);
        let mut cr = cl.clone();
        let refiner = Refiner::new(&ni, &nl.points, opts.sequence.registration, RefineOptions::default());
        refiner.refine(&mut cr, &ci);
        let how = opts.sequence.registration;
        let (np, cp, rp) = (&nl.points.points, &cl.points.points, &cr.points.points);
        let (om, lm, rm) = (register(&on, &oc, how)?, register(np, cp, how)?, register(np, rp, how)?);
        let dy = |n: &FeaturePoints, c: &FeaturePoints, m: Affine2, id| match (n.get(id), c.get(id)) {
            (Some(a), Some(b)) => m.transform_point2(b).y - a.y,
            _ => f32::NAN,
        };
        let y = |p: &FeaturePoints, id| p.get(id).map_or(f32::NAN, |v| v.y);
        let ap = |p: &FeaturePoints| 0.5 * (y(p, fp(3, 3)) - y(p, fp(3, 1)) + y(p, fp(3, 4)) - y(p, fp(3, 2))) / 1024.0;
        let (oa, la) = (ap(&on), ap(np));
        for (eye, (u, l)) in [(fp(3, 1), fp(3, 3)), (fp(3, 2), fp(3, 4))].into_iter().enumerate() {
            let iris = |p: &fba::estimate::PhotoPoints| p.irises.and_then(|i| i[eye]);
            let (ni_, ci_) = (iris(&nl.points), iris(&cl.points));
            let (icy, ir) = ni_.map_or((f32::NAN, f32::NAN), |i| (i.center[1], i.radius));
            let dcy = ci_.map_or(f32::NAN, |i| i.center[1]) - icy;
            let v = [dy(&on, &oc, om, u), dy(&on, &oc, om, l), dy(np, cp, lm, u), dy(np, cp, lm, l), dy(np, rp, rm, l)];
            // Through the true map (the oracle's registration), and the lower contour through it.
            let t = [dy(np, cp, om, u), dy(np, cp, om, l)];
            let (gn, gc) = (Grey::from_rgb(&ni), Grey::from_rgb(&ci));
            let mouth = np.get(fp(8, 3)).zip(np.get(fp(8, 4))).map_or(f32::NAN, |(a, b)| a.distance(b));
            let loose = ContourOptions { min_correlation: -1.0, ..ContourOptions::LOWER_LID };
            let fwd = om.inverse();
            let c = np.get(l).and_then(|p| contour_shift(&gn, &gc, p, glam::Vec2::Y, mouth, fwd, &loose));
            let up = ContourOptions { rise: false, ..loose };
            let cu = np.get(u).and_then(|p| contour_shift(&gn, &gc, p, glam::Vec2::Y, mouth, fwd, &up));
            extra.push(format!(
                "{:<18} {} | true-map iris dU {:6.2} dL {:6.2} | lower contour {:?} | upper fall {:?}",
                case.name,
                ["L", "R"][eye],
                t[0],
                t[1],
                c.map(|(a, b)| (format!("{a:.2}"), format!("{b:.3}"))),
                cu.map(|(a, b)| (format!("{a:.2}"), format!("{b:.3}")))
            ));
            println!(
                "{:<18} {} | {:6.2} {:6.2} | {:6.2} {:6.2} | {:6.2} | {:5.0} {:5.0} {:5.0} {:5.0} {:5.0} | {:6.2} {:6.2} {:5.2}",
                case.name,
                ["L", "R"][eye],
                v[0],
                v[1],
                v[2],
                v[3],
                v[4],
                v[0] / oa,
                -v[1] / oa,
                v[2] / la,
                -v[3] / la,
                -v[4] / la,
                y(np, u) - (icy - ir),
                icy + ir - y(np, l),
                dcy,
            );
        }
    }
    for e in extra {
        println!("{e}");
    }
    Ok(())
}

/// Luma profiles down each eye's middle (the neutral lid points' x, ±3 px across) in the
/// neutral render and in case `name`'s, with the oracle's and the located lids marked.
fn profiles(
    avatar: &fba::face::Avatar,
    est: &Estimator,
    oracle: &Oracle,
    opts: &EvalOptions,
    cases: &[Case],
    name: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let case = cases.iter().find(|c| c.name == name).ok_or("no such case")?;
    let neutral_case = Case { name: "n".into(), faps: Vec::new(), ..case.clone() };
    let on = oracle.case_points(avatar, &neutral_case, opts.side, &opts.play)?;
    let oc = oracle.case_points(avatar, case, opts.side, &opts.play)?;
    let ni = render_case(avatar, &neutral_case, opts.side, &opts.play)?;
    let ci = render_case(avatar, case, opts.side, &opts.play)?;
    let nl = photo_points(est, "n", &ni, &est.locate(&ni, None)?);
    let cl = photo_points(est, "c", &ci, &est.locate(&ci, None)?);
    let luma = |img: &image::RgbImage, x: i64, y: i64| -> f32 {
        let mut s = 0.0;
        for dx in -3..=3 {
            let p = img.get_pixel(
                (x + dx).clamp(0, img.width() as i64 - 1) as u32,
                y.clamp(0, img.height() as i64 - 1) as u32,
            );
            s += 0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2]);
        }
        s / 7.0
    };
    for (eye, (u, l)) in [(fp(3, 1), fp(3, 3)), (fp(3, 2), fp(3, 4))].into_iter().enumerate() {
        let (Some(pu), Some(pl)) = (nl.points.points.get(u), nl.points.points.get(l)) else { continue };
        let x = ((pu.x + pl.x) / 2.0).round() as i64;
        let y0 = pu.y.round() as i64;
        println!("eye {} x {x}: y, neutral luma, case luma, marks", ["L", "R"][eye]);
        let mark = |p: &FeaturePoints, id, tag: &str, y: i64| match p.get(id) {
            Some(v) if v.y.round() as i64 == y => format!(" {tag}"),
            _ => String::new(),
        };
        for y in y0 - 12..=y0 + 20 {
            let mut m = String::new();
            m += &mark(&on, u, "oU0", y);
            m += &mark(&on, l, "oL0", y);
            m += &mark(&oc, u, "oU", y);
            m += &mark(&oc, l, "oL", y);
            m += &mark(&nl.points.points, u, "iU0", y);
            m += &mark(&nl.points.points, l, "iL0", y);
            m += &mark(&cl.points.points, u, "iU", y);
            m += &mark(&cl.points.points, l, "iL", y);
            let bar = |v: f32| "#".repeat((v / 8.0) as usize);
            let (a, b) = (luma(&ni, x, y), luma(&ci, x, y));
            println!("{y:4} {a:6.1} {b:6.1} {:<32}|{:<32}|{m}", bar(a), bar(b));
        }
    }
    Ok(())
}

/// (case, eye, FAP, value sent, the value read with each setting).
type Row = (String, usize, u8, Option<i32>, Vec<f32>);

/// Lid FAPs 19-22 of every case by the iris model's points (through the located points'
/// registration, as the pipeline reads them) or by the lids' edges through the true map,
/// over a few edge settings: driven within 0.7-1.4 and spurious beyond 120, per setting.
fn sweep(
    avatar: &fba::face::Avatar,
    est: &Estimator,
    oracle: &Oracle,
    opts: &EvalOptions,
    cases: &[Case],
) -> Result<(), Box<dyn std::error::Error>> {
    let upper = |above: f32, below: f32, first_of: f32, before: f32, after: f32, down: f32| {
        (
            ContourOptions { above, below, up: 0.06, down, rise: false, ..ContourOptions::LOWER_LID },
            EdgeChoice { first_of, before, after },
        )
    };
    let lower =
        |first_of: f32, before: f32, after: f32| (ContourOptions::LOWER_LID, EdgeChoice { first_of, before, after });
    let u1 = upper(0.12, 0.05, 1.0, 0.06, 0.06, 0.15);
    let l1 = lower(1.0, 0.06, 0.06);
    let uppers: Vec<Vec<(ContourOptions, EdgeChoice)>> = vec![
        vec![],
        vec![u1],
        vec![u1, upper(0.12, 0.05, 0.5, 0.04, 0.02, 0.15)],
        vec![u1, upper(0.12, 0.05, 0.5, 0.06, 0.02, 0.15)],
        vec![u1, upper(0.12, 0.05, 0.5, 0.06, 0.03, 0.15)],
        vec![u1, upper(0.12, 0.05, 0.4, 0.06, 0.02, 0.15)],
        vec![u1, upper(0.12, 0.05, 0.3, 0.06, 0.02, 0.15)],
        vec![u1, upper(0.12, 0.05, 1.0, 0.06, 0.02, 0.15)],
    ];
    let lowers: Vec<Vec<(ContourOptions, EdgeChoice)>> = vec![
        vec![],
        vec![l1],
        vec![l1, lower(1.0, 0.02, 0.06)],
        vec![l1, lower(1.0, 0.03, 0.06)],
        vec![l1, lower(1.0, 0.02, 0.08)],
    ];
    let mut rows: Vec<Row> = Vec::new();
    for case in cases {
        let neutral_case = Case { name: "n".into(), faps: Vec::new(), ..case.clone() };
        let on = oracle.case_points(avatar, &neutral_case, opts.side, &opts.play)?;
        let oc = oracle.case_points(avatar, case, opts.side, &opts.play)?;
        let ni = render_case(avatar, &neutral_case, opts.side, &opts.play)?;
        let ci = render_case(avatar, case, opts.side, &opts.play)?;
        let nl = photo_points(est, "n", &ni, &est.locate(&ni, None)?);
        let cl = photo_points(est, "c", &ci, &est.locate(&ci, None)?);
        let how = opts.sequence.registration;
        let (np, cp) = (&nl.points.points, &cl.points.points);
        let (om, lm) = (register(&on, &oc, how)?, register(np, cp, how)?);
        let fwd = om.inverse();
        let (gn, gc) = (Grey::from_rgb(&ni), Grey::from_rgb(&ci));
        let mouth = np.get(fp(8, 3)).zip(np.get(fp(8, 4))).map_or(f32::NAN, |(a, b)| a.distance(b));
        let y = |p: &FeaturePoints, id| p.get(id).map_or(f32::NAN, |v| v.y);
        let la = 0.5 * (y(np, fp(3, 3)) - y(np, fp(3, 1)) + y(np, fp(3, 4)) - y(np, fp(3, 2))) / 1024.0;
        let dy = |id| match (np.get(id), cp.get(id)) {
            (Some(a), Some(b)) => lm.transform_point2(b).y - a.y,
            _ => f32::NAN,
        };
        for (eye, (u, l)) in [(fp(3, 1), fp(3, 3)), (fp(3, 2), fp(3, 4))].into_iter().enumerate() {
            let (fu, fl) = (19 + eye as u8, 21 + eye as u8);
            let measure = |id, s: &Vec<(ContourOptions, EdgeChoice)>| -> f32 {
                let fallback = dy(id);
                let Some(p) = np.get(id) else { return fallback };
                s.iter()
                    .find_map(|(c, e)| contour_shift_with(&gn, &gc, p, glam::Vec2::Y, mouth, fwd, c, e))
                    .map_or(fallback, |(v, _)| v)
            };
            rows.push((case.name.clone(), eye, fu, case.sent(fu), uppers.iter().map(|s| measure(u, s) / la).collect()));
            rows.push((
                case.name.clone(),
                eye,
                fl,
                case.sent(fl),
                lowers.iter().map(|s| -measure(l, s) / la).collect(),
            ));
        }
    }
    for (kind, fs, n) in [("upper", [19u8, 20], uppers.len()), ("lower", [21, 22], lowers.len())] {
        for k in 0..n {
            let (mut driven, mut within, mut spurious) = (0, 0, 0);
            let mut notes = String::new();
            for (case, _, f, sent, v) in rows.iter().filter(|r| fs.contains(&r.2)) {
                let x = v.get(k).copied().unwrap_or(f32::NAN);
                match sent {
                    Some(s) => {
                        driven += 1;
                        let g = x / *s as f32;
                        if (0.7..=1.4).contains(&g) {
                            within += 1;
                        }
                        notes += &format!(" {case}:{f}={g:.2}");
                    }
                    None if x.abs() > 120.0 => {
                        spurious += 1;
                        notes += &format!(" {case}:{f}*{x:.0}");
                    }
                    None => {}
                }
            }
            println!("{kind} setting {k}: driven {driven} within {within} spurious {spurious} |{notes}");
        }
    }
    Ok(())
}

/// The closed loop (`fba eval-synthesis`) with a few lid settings: the summary and the
/// eyelid group per setting.
fn variants(
    avatar: &fba::face::Avatar,
    path: &std::path::Path,
    est: &Estimator,
    opts: &EvalOptions,
    cases: &[Case],
) -> Result<(), Box<dyn std::error::Error>> {
    use fba::estimate::lids::{LidEdge, LidOptions};
    let skin = |first_of: f32, before: f32, after: f32| Some(EdgeChoice { first_of, before, after });
    let with = |c: ContourOptions, w: f32| LidEdge {
        contour: c,
        whole: EdgeChoice { first_of: 1.0, before: w, after: w },
        skin_side: None,
    };
    let u = ContourOptions::UPPER_LID;
    let settings: Vec<(&str, Option<LidOptions>)> = vec![
        ("session 12", Some(LidOptions { lower: LidEdge { skin_side: None, ..LidEdge::LOWER }, upper: None })),
        ("default", Some(LidOptions::default())),
        (
            "upper above 0.08",
            Some(LidOptions { upper: Some(with(ContourOptions { above: 0.08, ..u }, 0.06)), ..LidOptions::default() }),
        ),
        ("upper window 0.04", Some(LidOptions { upper: Some(with(u, 0.04)), ..LidOptions::default() })),
        ("upper window 0.08", Some(LidOptions { upper: Some(with(u, 0.08)), ..LidOptions::default() })),
        (
            "upper up 0.04 down 0.1",
            Some(LidOptions {
                upper: Some(with(ContourOptions { up: 0.04, down: 0.1, ..u }, 0.06)),
                ..LidOptions::default()
            }),
        ),
        ("lower 2-stage, no upper", Some(LidOptions { upper: None, ..LidOptions::default() })),
        (
            "+ skin side 0.5 .04/.02",
            Some(LidOptions {
                upper: Some(LidEdge { skin_side: skin(0.5, 0.04, 0.02), ..LidEdge::UPPER }),
                ..LidOptions::default()
            }),
        ),
        (
            "+ skin side 0.5 .04/.02 c0.95",
            Some(LidOptions {
                upper: Some(LidEdge {
                    contour: ContourOptions { min_correlation: 0.95, ..u },
                    skin_side: skin(0.5, 0.04, 0.02),
                    ..LidEdge::UPPER
                }),
                ..LidOptions::default()
            }),
        ),
        (
            "+ skin side 1.0 .06/.02",
            Some(LidOptions {
                upper: Some(LidEdge { skin_side: skin(1.0, 0.06, 0.02), ..LidEdge::UPPER }),
                ..LidOptions::default()
            }),
        ),
        (
            "+ skin side 0.5 .06/.03",
            Some(LidOptions {
                upper: Some(LidEdge { skin_side: skin(0.5, 0.06, 0.03), ..LidEdge::UPPER }),
                ..LidOptions::default()
            }),
        ),
        (
            "upper c0.95",
            Some(LidOptions {
                upper: Some(with(ContourOptions { min_correlation: 0.95, ..u }, 0.06)),
                ..LidOptions::default()
            }),
        ),
    ];
    for (name, lids) in settings {
        let o = EvalOptions { refine: Some(RefineOptions { lids, ..RefineOptions::default() }), ..opts.clone() };
        let r = fba::synthesis_eval::evaluate(est, avatar, &path.display().to_string(), cases, &o, &mut |_, _| {})?;
        let s = r.summary();
        let g = r.groups().into_iter().find(|g| g.group == "eyelids");
        println!(
            "{name:<28} within {} of {}, spurious {} | eyelids {:?}",
            s.within,
            s.driven,
            s.spurious,
            g.map(|g| (g.driven, g.within, g.median_gain.map(|m| (m * 100.0).round() / 100.0), g.spurious))
        );
        let mut case = "";
        for line in r.text().lines() {
            if let Some(c) = line.strip_prefix("case ") {
                case = c;
            } else if line.contains("eyelid") && !line.starts_with("eyelids") {
                println!("    {case:<20} {}", line.trim());
            }
        }
    }
    Ok(())
}
