//! The GPU backend through the command line and the backend choice, on a real adapter:
//! `eval --backend gpu` answers every line like the CPU, `plan --backend gpu` finds a front whose
//! hypervolume is the CPU run's within 0.5 %, and `select_backend(Auto)` takes the GPU only for a
//! hardware adapter and a problem the shaders can take. Ignored, with the reason, without an
//! adapter (`gpu_support`); `tests/cli_backend.rs` covers the machine without a driver.

#[macro_use]
mod gpu_support;
mod cli_support;
mod quality;

use std::sync::Arc;

use cli_support::{run, small_plan, temp_dir};
use gpu_support::floats;
use serde_json::Value;
use trajswarm::eval::gpu::{GpuContext, MAX_VIA};
use trajswarm::eval::{BackendKind, select_backend};
use trajswarm::scenario::Scenario;

fn main() -> std::process::ExitCode {
    gpu_support::main(
        &[
            gpu!(eval_on_the_gpu_answers_like_the_cpu),
            gpu!(eval_on_the_gpu_answers_every_line_the_cpu_answers),
            gpu!(plan_on_the_gpu_matches_the_cpu_hypervolume),
            gpu!(auto_takes_the_gpu_only_for_a_hardware_adapter),
            gpu!(robot_scenarios_plan_on_the_gpu),
        ],
        &[],
    )
}

/// The one JSON line `eval` prints for one request.
fn one_line(stdout: &str) -> Value {
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    serde_json::from_str(lines[0]).expect("JSON answer")
}

/// The GPU's answer `gpu` agrees with the CPU's `cpu`: objectives within 1e-4 relative,
/// ratios within 1e-3, the same feasibility. Both give the same, non-zero number of values in
/// every list, so a short answer fails rather than passing the zips.
fn assert_answers_agree(gpu: &Value, cpu: &Value) {
    let (g, c) = (floats(&gpu["objectives"]), floats(&cpu["objectives"]));
    assert!(
        g.len() == c.len() && c.len() == 3,
        "objectives: gpu {g:?} vs cpu {c:?}"
    );
    for (g, c) in g.iter().zip(c) {
        assert!(
            (g - c).abs() <= 1e-4 * c.abs(),
            "objective gpu {g} vs cpu {c}"
        );
    }
    for cat in ["angle", "velocity", "acceleration", "jerk", "torque"] {
        let (g, c) = (floats(&gpu["ratios"][cat]), floats(&cpu["ratios"][cat]));
        assert!(
            g.len() == c.len() && !c.is_empty(),
            "{cat} ratios: gpu {g:?} vs cpu {c:?}"
        );
        for (g, c) in g.iter().zip(c) {
            assert!((g - c).abs() <= 1e-3, "{cat} ratio gpu {g} vs cpu {c}");
        }
    }
    assert_eq!(gpu["feasible"], cpu["feasible"]);
}

/// `--backend gpu` answers like the CPU (the paper's C is 0.7 % inside the torque limit).
/// `--table` with it is refused.
fn eval_on_the_gpu_answers_like_the_cpu(_: &Arc<GpuContext>) {
    let dt = "1.199,2.4455,1.7167,1.9137,1.8134";
    let (ok, gpu, err) = run(&["eval", "--backend", "gpu", "--dt", dt], "");
    assert!(ok, "{err}");
    assert!(err.contains("backend: gpu"), "{err}");
    let (ok, cpu, err) = run(&["eval", "--backend", "cpu", "--dt", dt], "");
    assert!(ok, "{err}");
    assert_answers_agree(&one_line(&gpu), &one_line(&cpu));
    let (ok, _, err) = run(&["eval", "--backend", "gpu", "--table", "--dt", dt], "");
    assert!(!ok && err.contains("--table"), "{err}");
}

/// A pipe of mixed lines gets the same answers on both backends, line for line: lines with
/// their own via points (3, 4 and 9 of them, where the scenario has 6), `times` and `dt`
/// lines, and the same error for a non-positive interval and for a wrong count, with the
/// same exit status.
fn eval_on_the_gpu_answers_every_line_the_cpu_answers(_: &Arc<GpuContext>) {
    let via9: Vec<Vec<f64>> = (0..9)
        .map(|k| {
            (0..6)
                .map(|j| 0.1 * ((k * (j + 2)) % 7) as f64 - 0.3)
                .collect()
        })
        .collect();
    let lines = [
        r#"{"dt":[1.2,2.0,1.5],"via":[[0,0,0,0,0,0],[0.5,0.3,-0.2,0.1,0.2,0.0],[1.0,-0.4,0.3,0.0,-0.1,0.2],[0.2,0.1,0.0,0.3,0.0,-0.1]]}"#.to_string(),
        r#"{"dt":[1.199,2.4455,1.7167,1.9137,1.8134]}"#.to_string(),
        r#"{"times":[0,1,2],"via":[[0,0,0,0,0,0],[0.3,0.2,0.1,0,0,0],[0.6,0.1,-0.1,0.2,0,0]]}"#.to_string(),
        r#"{"dt":[1.0,-1.0,1.0,1,1]}"#.to_string(),
        format!(r#"{{"dt":[1,1.5,1,1.2,0.9,1.1,1,1.3],"via":{}}}"#, serde_json::json!(via9)),
        r#"{"dt":[1.0,1.0]}"#.to_string(),
    ];
    let input = lines.join("\n") + "\n";
    let (ok_gpu, gpu, err) = run(&["eval", "--backend", "gpu"], &input);
    assert!(err.contains("backend: gpu"), "{err}");
    let (ok_cpu, cpu, _) = run(&["eval", "--backend", "cpu"], &input);
    assert_eq!(ok_gpu, ok_cpu);
    assert!(!ok_cpu, "two lines are bad");
    let (gpu, cpu): (Vec<&str>, Vec<&str>) = (gpu.lines().collect(), cpu.lines().collect());
    assert_eq!(gpu.len(), lines.len(), "{gpu:?}");
    assert_eq!(cpu.len(), lines.len(), "{cpu:?}");
    let mut answered = 0;
    for (g, c) in gpu.iter().zip(&cpu) {
        let (g, c): (Value, Value) = (
            serde_json::from_str(g).expect("JSON"),
            serde_json::from_str(c).expect("JSON"),
        );
        if c.get("error").is_some() {
            assert_eq!(g["error"], c["error"]);
        } else {
            assert_answers_agree(&g, &c);
            answered += 1;
        }
    }
    assert_eq!(answered, 4);
}

/// A GPU run of `plan` says so in front.json and finds a front as good as the CPU run of the
/// same seed: the float32 evaluations change the swarm's path, so the fronts differ in detail,
/// but their normalised hypervolumes agree within 0.5 % (measured on lavapipe: equal to
/// 6 digits, 1.040976).
fn plan_on_the_gpu_matches_the_cpu_hypervolume(_: &Arc<GpuContext>) {
    let (gdir, cdir) = (temp_dir("plan-gpu"), temp_dir("plan-cpu"));
    let (gpu, cpu) = (small_plan(3, "gpu", &gdir), small_plan(3, "cpu", &cdir));
    let backend = gpu["backend"].as_str().expect("backend");
    assert!(!backend.starts_with("cpu"), "{backend}");
    let choice = gpu["backend_choice"].as_str().expect("backend_choice");
    assert!(choice.contains("--backend gpu"), "{choice}");
    let (hg, hc) = (
        quality::front_file_hypervolume(&gpu),
        quality::front_file_hypervolume(&cpu),
    );
    eprintln!("plan 20 x 5, seed 3: normalised HV gpu {hg:.6}, cpu {hc:.6}");
    assert!(hc > 0.1, "the CPU run found a front: HV {hc}");
    assert!(
        (hg - hc).abs() <= 0.005 * hc,
        "normalised HV gpu {hg} vs cpu {hc}"
    );
    for d in [gdir, cdir] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// `Auto` runs the CPU on a software adapter (and says so), the GPU on a hardware one;
/// `Gpu` takes any adapter. A problem beyond the shaders' maxima is an error for `Gpu` that
/// names the limit, and the CPU with the reason for `Auto`.
fn auto_takes_the_gpu_only_for_a_hardware_adapter(ctx: &Arc<GpuContext>) {
    let problem = Scenario::paper().problem().expect("paper problem");
    let auto = select_backend(BackendKind::Auto, &problem).expect("auto never fails");
    if ctx.is_software() {
        assert!(!auto.on_gpu, "{}", auto.reason);
        assert!(
            auto.reason.starts_with("backend: cpu (auto: ")
                && auto.reason.contains("only a software adapter"),
            "{}",
            auto.reason
        );
    } else {
        assert!(auto.on_gpu, "{}", auto.reason);
        assert!(
            auto.reason.contains("auto: a GPU adapter"),
            "{}",
            auto.reason
        );
    }
    let gpu = select_backend(BackendKind::Gpu, &problem).expect("--backend gpu");
    assert!(
        gpu.on_gpu && gpu.reason.contains("--backend gpu"),
        "{}",
        gpu.reason
    );

    let rows: Vec<Vec<f64>> = problem
        .via()
        .chunks(problem.n_joints())
        .map(<[f64]>::to_vec)
        .collect();
    let too_many = problem
        .with_via(
            (0..=MAX_VIA)
                .map(|i| rows[i % rows.len()].clone())
                .collect(),
        )
        .expect("a CPU problem of 33 via points");
    let err = select_backend(BackendKind::Gpu, &too_many)
        .err()
        .expect("33 via points on the GPU");
    assert!(err.to_string().contains(&MAX_VIA.to_string()), "{err}");
    let auto = select_backend(BackendKind::Auto, &too_many).expect("auto never fails");
    assert!(!auto.on_gpu, "{}", auto.reason);
    assert!(
        auto.reason.starts_with("backend: cpu (auto: "),
        "{}",
        auto.reason
    );
    if !ctx.is_software() {
        assert!(
            auto.reason.contains(&MAX_VIA.to_string()),
            "{}",
            auto.reason
        );
    }
}

/// The URDF robots' example scenarios (UR5, the 7-joint Panda with asymmetric and jerk limits,
/// the Z1) plan on the GPU to a front of feasible trajectories, as on the CPU
/// (tests/example_scenarios.rs).
fn robot_scenarios_plan_on_the_gpu(_ctx: &Arc<GpuContext>) {
    for (stem, first_joint) in [
        ("ur5", "shoulder_pan_joint"),
        ("panda", "panda_joint1"),
        ("z1", "joint1"),
    ] {
        let front = cli_support::plan_feasible_front(stem, "gpu");
        let members = front["front"].as_array().expect("front members");
        let names = front["joint_names"].as_array().expect("joint names");
        assert_eq!(
            names.len(),
            members[0]["ratios"]["jerk"].as_array().unwrap().len()
        );
        assert_eq!(names[0], first_joint);
    }
}
