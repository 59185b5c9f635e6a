//! The racing environment: reward, every termination reason, seeds, auto-reset, VecEnv = N envs.

use griplimit::config::Validate;
use griplimit::driver::{BaselineConfig, BaselineDriver, Driver};
use griplimit::env::{AutoReset, Env, Observation, Shared, Termination, VecEnv, VecEnvSnapshot};
use griplimit::train::RunFile;
use griplimit::vehicle::Controls;
use std::path::Path;
use std::sync::Arc;

fn paper() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/configs/train/paper.toml"))
        .unwrap()
}

/// The paper's run file with edits, on the oval unless `brondehach`.
fn shared(edit: impl Fn(String) -> String) -> Arc<Shared> {
    let text = edit(paper().replace("tracks/brondehach.toml", "tracks/oval.toml"));
    RunFile::from_toml_str(&text, Path::new("configs/train/test.toml")).unwrap().shared().unwrap()
}

fn state(t: String) -> String {
    t.replace("observation = \"pixels\"", "observation = \"state\"")
}

/// Runs `actions(step)` until the episode ends; returns (rewards, final info).
fn run(
    env: &mut Env,
    max: usize,
    act: impl Fn(usize, &Env) -> [f64; 2],
) -> (Vec<f64>, griplimit::env::Info, bool) {
    let mut rewards = Vec::new();
    for k in 0..max {
        let a = act(k, env);
        let r = env.step(a).unwrap();
        rewards.push(r.reward);
        if r.terminated || r.truncated {
            return (rewards, r.info, r.terminated);
        }
    }
    panic!("episode did not end in {max} steps");
}

#[test]
fn a_step_of_one_pedal_given_apart_is_the_action_step() {
    // step_pedals with the single-pedal split of an action steps exactly as the action does
    let sh = shared(state);
    let (mut a, mut b) = (Env::new(sh.clone(), 1).unwrap(), Env::new(sh.clone(), 1).unwrap());
    a.reset(Some(3)).unwrap();
    b.reset(Some(3)).unwrap();
    let mut driver = BaselineDriver::new(&sh.track, &sh.car, BaselineConfig::default(), 9.81);
    for _ in 0..200 {
        let c = driver.act(&a.core.sim);
        let ra = a.step([c.throttle_brake(), c.steer]).unwrap();
        let rb = b.step_pedals(Controls::new(c.throttle_brake(), c.steer)).unwrap();
        assert_eq!(ra.observation, rb.observation);
        assert_eq!(ra.reward.to_bits(), rb.reward.to_bits());
    }
    // both pedals at once: the car is not where the pedals' difference takes it
    let c = Controls::pedals(1.0, 0.5, 0.0);
    let (ra, rb) = (a.step([0.5, 0.0]).unwrap(), b.step_pedals(c).unwrap());
    assert_ne!(ra.info.sample.vx_mps, rb.info.sample.vx_mps);
    // the reward's action term sees throttle less brake: inside the bound, no penalty
    assert_eq!(rb.info.action_penalty, 0.0);
}

#[test]
fn reward_is_centreline_progress_on_a_scripted_drive() {
    let sh = shared(state);
    let mut env = Env::new(sh.clone(), 1).unwrap();
    env.reset(Some(1)).unwrap();
    let mut total = 0.0;
    let mut driver = BaselineDriver::new(&sh.track, &sh.car, BaselineConfig::default(), 9.81);
    for _ in 0..300 {
        let c = driver.act(&env.core.sim);
        let r = env.step([c.throttle_brake(), c.steer]).unwrap();
        assert!(!r.terminated && !r.truncated);
        assert!(
            (r.reward - r.info.progress_m).abs() < 1e-12,
            "reward {} vs progress {}",
            r.reward,
            r.info.progress_m
        );
        total += r.reward;
    }
    assert!((total - env.core.sim.odometer.distance_m).abs() < 1e-9);
    assert!(total > 100.0, "drove only {total} m");
}

#[test]
fn out_of_bound_actions_are_clipped_and_penalised() {
    let sh = shared(state);
    let mut env = Env::new(sh, 1).unwrap();
    env.reset(Some(1)).unwrap();
    let r = env.step([1.1, -1.2]).unwrap();
    assert_eq!(r.info.action_penalty, 0.0, "within ±p_bnd there is no penalty");
    let r = env.step([2.0, 0.0]).unwrap();
    assert!((r.info.action_penalty - 15.0 * 0.8f64.powi(2)).abs() < 1e-12);
    assert!((r.reward - (r.info.progress_m - r.info.action_penalty)).abs() < 1e-12);
    assert_eq!(r.info.sample.throttle, 1.0, "the car sees the clipped action");
}

/// The baseline driver from instance 1's seeded start until the episode ends (a lap of the oval).
fn baseline_lap(sh: &Arc<Shared>) -> (Vec<f64>, griplimit::env::Info, bool) {
    let mut env = Env::new(sh.clone(), 1).unwrap();
    env.reset(Some(1)).unwrap();
    let driver = std::cell::RefCell::new(BaselineDriver::new(
        &sh.track,
        &sh.car,
        BaselineConfig::default(),
        9.81,
    ));
    run(&mut env, 2000, |_, e| {
        let c = driver.borrow_mut().act(&e.core.sim);
        [c.throttle_brake(), c.steer]
    })
}

/// A lap ends terminated, with the finish reward and its lap time; with `env.finish_truncates`
/// the same lap ends truncated, keeping its termination, lap time and finish reward (the learner
/// then bootstraps from its final observation's value).
#[test]
fn finishing_the_lap_gives_the_finish_reward() {
    for truncates in [false, true] {
        let sh = shared(|t| {
            state(t).replace(
                "instances = 24",
                &format!("instances = 24\nfinish_truncates = {truncates}"),
            )
        });
        assert_eq!(sh.env.finish_truncates, truncates);
        let (rewards, info, terminated) = baseline_lap(&sh);
        assert_eq!(terminated, !truncates);
        assert_eq!(info.termination, Some(Termination::Finished));
        let last = *rewards.last().unwrap();
        assert!((last - (info.progress_m + 100.0)).abs() < 1e-9, "last reward {last}");
        let ep = info.episode.unwrap();
        assert_eq!((ep.truncated, ep.end_name()), (truncates, "finished"));
        assert!(ep.distance_m > sh.track.length_m - 19.3);
        assert!(ep.lap_time_s.is_some());
    }
}

#[test]
fn leaving_the_track_turning_back_damage_backwards_and_low_progress() {
    // off track: steering gently left on the straight
    let sh = shared(state);
    let mut env = Env::new(sh.clone(), 1).unwrap();
    env.reset(Some(1)).unwrap();
    let (rw, info, _) = run(&mut env, 400, |k, _| [if k < 40 { 0.5 } else { 0.0 }, 0.12]);
    assert_eq!(info.termination, Some(Termination::OffTrack));
    assert!(info.sample.track_pos.abs() > 1.2);
    assert!((rw.last().unwrap() - (info.progress_m - 10.0)).abs() < 1e-9);

    // turned back: start pointing 100° away from the track direction, on the road
    let sh = shared(|t| state(t).replace("start_s_m = 0.0", "start_s_m = 50.0"));
    let mut core = griplimit::env::EnvCore::new(sh.clone(), 1);
    core.begin_episode(Some(1)).unwrap();
    core.sim.reset(griplimit::sim::StartState {
        heading_offset_rad: 100f64.to_radians(),
        ..griplimit::sim::StartState::at(50.0)
    });
    let (_, _, _, info) = core.physics_step([0.0, 0.0]).unwrap();
    assert_eq!(info.termination, Some(Termination::TurnedBack));

    // damage: into the barrier (off-track limit relaxed so the barrier is reached first)
    let sh = shared(|t| state(t).replace("off_track_limit = 1.2", "off_track_limit = 5.0"));
    let mut core = griplimit::env::EnvCore::new(sh.clone(), 1);
    core.begin_episode(Some(1)).unwrap();
    core.sim.reset(griplimit::sim::StartState {
        heading_offset_rad: std::f64::consts::FRAC_PI_2 * 0.9,
        speed_mps: 10.0,
        ..griplimit::sim::StartState::at(50.0)
    });
    let mut term = None;
    for _ in 0..100 {
        let (_, done, _, info) = core.physics_step([0.0, 0.0]).unwrap();
        if done {
            term = info.termination;
            break;
        }
    }
    assert_eq!(term, Some(Termination::Damaged));

    // backwards: rolling backwards along the track
    let mut core = griplimit::env::EnvCore::new(shared(state), 1);
    core.begin_episode(Some(1)).unwrap();
    core.sim.reset(griplimit::sim::StartState {
        speed_mps: -3.0,
        ..griplimit::sim::StartState::at(50.0)
    });
    let (r, done, _, info) = core.physics_step([0.0, 0.0]).unwrap();
    assert!(done);
    assert_eq!(info.termination, Some(Termination::Backwards));
    assert!((r - (info.progress_m - 10.0)).abs() < 1e-9);

    // low progress: standing still with an out-of-bound steer keeps the return below zero
    let mut env = Env::new(shared(state), 1).unwrap();
    env.reset(Some(1)).unwrap();
    let (rw, info, _) = run(&mut env, 600, |_, _| [0.0, 1.3]);
    assert_eq!(info.termination, Some(Termination::LowProgress));
    assert_eq!(rw.len(), 501);
}

#[test]
fn truncation_after_max_steps() {
    let mut env =
        Env::new(shared(|t| state(t).replace("max_steps = 6000", "max_steps = 30")), 1).unwrap();
    env.reset(Some(1)).unwrap();
    let (rw, info, terminated) = run(&mut env, 100, |_, _| [0.3, 0.0]);
    assert!(!terminated);
    assert_eq!(rw.len(), 30);
    let ep = info.episode.unwrap();
    assert!(ep.truncated && ep.termination.is_none());
}

fn random_start(t: String) -> String {
    t.replace("start = \"line\"", "start = \"random\"")
        .replace("start_speed_mps = 0.0", "start_speed_mps = 20.0")
}

#[test]
fn seeds_reproduce_episodes_exactly() {
    let sh = shared(random_start);
    let play = |seed: u64| {
        let mut env = Env::new(sh.clone(), 0).unwrap();
        let (o0, i0) = env.reset(Some(seed)).unwrap();
        let mut trace = vec![(o0, 0.0)];
        for k in 0..60 {
            let r = env.step([0.5, ((k as f64) * 0.1).sin() * 0.3]).unwrap();
            trace.push((r.observation, r.reward));
        }
        (i0.sample.s_m, trace)
    };
    let (s1, a) = play(7);
    let (s2, b) = play(7);
    let (s3, _) = play(8);
    assert_eq!(s1, s2);
    assert_ne!(s1, s3, "another seed starts elsewhere");
    assert_eq!(a, b, "pixel observations and rewards are bit-identical");
    assert!(matches!(a[0].0, Observation::Pixels(ref p) if p.len() == 4 * 84 * 84));
}

#[test]
fn pixel_observation_is_a_stack_of_four_frames_oldest_first() {
    let sh = shared(|t| t);
    let mut env = Env::new(sh, 0).unwrap();
    let (Observation::Pixels(o0), _) = env.reset(Some(0)).unwrap() else { panic!() };
    let f = 84 * 84;
    // after reset all four frames are the first frame
    assert!((1..4).all(|k| o0[k * f..(k + 1) * f] == o0[..f]));
    let mut obs = vec![o0];
    for _ in 0..3 {
        let r = env.step([1.0, 0.0]).unwrap();
        let Observation::Pixels(o) = r.observation else { panic!() };
        obs.push(o);
    }
    // the newest frame of step k is the second newest of step k+1
    for k in 0..3 {
        assert_eq!(obs[k][3 * f..], obs[k + 1][2 * f..3 * f]);
    }
    assert_eq!(env.observation_space().shape, vec![4, 84, 84]);
    assert_eq!(env.action_space().shape, vec![2]);
}

#[test]
fn vec_env_auto_resets_and_keeps_the_final_observation() {
    // a short truncation so episodes end quickly
    let sh = shared(|t| state(t).replace("max_steps = 6000", "max_steps = 5"));
    let mut v = VecEnv::new(sh, 3, 2).unwrap();
    v.reset(1).unwrap();
    let mut ended = None;
    for _ in 0..5 {
        ended = Some(v.step(&[[1.0, 0.0]; 3]).unwrap());
    }
    let res = ended.unwrap();
    for r in &res {
        assert!(r.truncated);
        let fin = r.info.final_observation.clone().expect("final observation kept");
        assert_ne!(fin, r.observation, "the returned observation is the next episode's first");
        assert_eq!(r.info.episode.as_ref().unwrap().steps, 5);
    }
    // the next step belongs to the new episode
    let r = v.step(&[[0.0, 0.0]; 3]).unwrap();
    assert!(r.iter().all(|x| !x.truncated && x.info.final_observation.is_none()));
}

#[test]
fn next_step_autoreset_resets_in_the_step_after_the_end() {
    // pixels: the reset step renders the new episode's first frame into a fresh stack
    let sh = shared(|t| t.replace("max_steps = 6000", "max_steps = 5"));
    let mut v = VecEnv::new(sh.clone(), 2, 2).unwrap();
    v.set_autoreset(AutoReset::NextStep);
    let first = v.reset(1).unwrap();
    let mut last = None;
    for _ in 0..5 {
        last = Some(v.step(&[[1.0, 0.0]; 2]).unwrap());
    }
    for r in last.unwrap() {
        assert!(r.truncated && r.info.episode.is_some());
        assert!(r.info.final_observation.is_none() && r.info.reset_sample.is_none());
        assert!(r.info.sample.distance_m > 0.1, "the ending step returns the episode's last state");
    }
    // the next step ignores the action and returns the new episode's first observation
    let r = v.step(&[[1.0, 1.0]; 2]).unwrap();
    for (k, x) in r.iter().enumerate() {
        assert!(!x.terminated && !x.truncated && x.reward == 0.0);
        assert_eq!(x.info.sample.distance_m, 0.0);
        assert_eq!(x.observation, first[k].0, "a line start: the reset's first observation");
    }
    // and the step after that moves the car again
    let r = v.step(&[[1.0, 0.0]; 2]).unwrap();
    assert!(r.iter().all(|x| x.info.sample.distance_m > 0.0 && x.info.progress_m > 0.0));
}

#[test]
fn vec_env_of_n_equals_n_single_envs() {
    vec_env_equals_single_envs(|t| random_start(t).replace("max_steps = 6000", "max_steps = 25"));
}

/// Observations, rewards, ends and the final observations of finished episodes of a vec env of 3
/// pixel instances (same-step autoreset, on 2 and 3 workers taking the instances' physics in any
/// order) against 3 single envs.
fn vec_env_equals_single_envs(edit: impl Fn(String) -> String) {
    let sh = shared(edit);
    assert_eq!(sh.env.observation, griplimit::env::ObservationKind::Pixels);
    let n = 3;
    let acts = |k: usize, i: usize| [0.8 - 0.1 * i as f64, ((k + i) as f64 * 0.2).sin() * 0.4];
    type Trace = Vec<(Observation, f64, bool, Option<Observation>)>;
    let mut traces: Vec<Vec<Trace>> = Vec::new();
    for threads in [2, 3] {
        let mut v = VecEnv::new(sh.clone(), n, threads).unwrap();
        let first = v.reset(100).unwrap();
        let mut vec_trace: Vec<Trace> =
            (0..n).map(|i| vec![(first[i].0.clone(), 0.0, false, None)]).collect();
        for k in 0..40 {
            let a: Vec<[f64; 2]> = (0..n).map(|i| acts(k, i)).collect();
            for (i, r) in v.step(&a).unwrap().into_iter().enumerate() {
                vec_trace[i].push((
                    r.observation,
                    r.reward,
                    r.truncated || r.terminated,
                    r.info.final_observation,
                ));
            }
        }
        traces.push(vec_trace);
    }
    let mut ends = 0;
    for i in 0..n {
        let mut env = Env::new(sh.clone(), i as u64).unwrap();
        let (o, _) = env.reset(Some(100 + i as u64)).unwrap();
        let mut trace = vec![(o, 0.0, false, None)];
        for k in 0..40 {
            let r = env.step(acts(k, i)).unwrap();
            let done = r.truncated || r.terminated;
            ends += done as usize;
            let (obs, fin) = if done {
                (env.reset(None).unwrap().0, Some(r.observation))
            } else {
                (r.observation, None)
            };
            trace.push((obs, r.reward, done, fin));
        }
        for t in &traces {
            assert_eq!(trace, t[i], "instance {i}");
        }
    }
    assert!(ends >= n, "every instance restarts at least once ({ends} ends)");
}

/// Random starts at 20 m/s on the oval, pixels, with `env.start_motion_frames`.
fn motion_frames(t: String) -> String {
    random_start(t).replace("instances = 24", "instances = 24\nstart_motion_frames = true")
}

fn frames_of(o: &Observation) -> Vec<&[u8]> {
    let Observation::Pixels(p) = o else { panic!("pixels expected") };
    p.chunks_exact(84 * 84).collect()
}

#[test]
fn motion_frames_show_a_start_at_speed_arriving_and_a_start_at_rest_standing() {
    let (moving, plain) = (shared(motion_frames), shared(random_start));
    let (a, _) = Env::new(moving, 0).unwrap().reset(Some(3)).unwrap();
    let (b, _) = Env::new(plain, 0).unwrap().reset(Some(3)).unwrap();
    let (fa, fb) = (frames_of(&a), frames_of(&b));
    assert_eq!(fa.len(), 4);
    // the newest frame is the start view; without the option it fills the stack
    assert_eq!(fa[3], fb[3]);
    assert!(fb.iter().all(|f| *f == fb[0]));
    // with it each older frame is another view (the car 1, 2, 3 control steps back)
    for i in 0..3 {
        assert_ne!(fa[i], fa[i + 1], "frames {i} and {}", i + 1);
    }
    // a line start from rest: the car stands, so the four views are the same
    let rest =
        shared(|t| t.replace("instances = 24", "instances = 24\nstart_motion_frames = true"));
    let (c, _) = Env::new(rest, 0).unwrap().reset(Some(3)).unwrap();
    let fc = frames_of(&c);
    assert!(fc.iter().all(|f| *f == fc[0]));
}

#[test]
fn motion_frames_in_a_vec_env_equal_single_envs_in_both_autoreset_modes() {
    let edit = |t: String| motion_frames(t).replace("max_steps = 6000", "max_steps = 25");
    vec_env_equals_single_envs(edit);
    // next-step autoreset: the step after an end ignores its action and returns the new
    // episode's first observation, its stack drawn from the start poses
    let sh = shared(edit);
    let acts = |k: usize, i: usize| [0.8 - 0.1 * i as f64, ((k + i) as f64 * 0.2).sin() * 0.4];
    let mut v = VecEnv::new(sh.clone(), 2, 2).unwrap();
    v.set_autoreset(AutoReset::NextStep);
    let first = v.reset(7).unwrap();
    let mut got: Vec<Vec<Observation>> = (0..2).map(|i| vec![first[i].0.clone()]).collect();
    for k in 0..40 {
        let a: Vec<[f64; 2]> = (0..2).map(|i| acts(k, i)).collect();
        for (i, r) in v.step(&a).unwrap().into_iter().enumerate() {
            got[i].push(r.observation);
        }
    }
    let mut resets = 0;
    for (i, got) in got.iter().enumerate() {
        let mut env = Env::new(sh.clone(), 0).unwrap();
        let mut want = vec![env.reset(Some(7 + i as u64)).unwrap().0];
        let mut pending = false;
        for k in 0..40 {
            if pending {
                want.push(env.reset(None).unwrap().0);
                pending = false;
                resets += 1;
            } else {
                let r = env.step(acts(k, i)).unwrap();
                pending = r.terminated || r.truncated;
                want.push(r.observation);
            }
        }
        assert_eq!(&want, got, "instance {i}");
    }
    assert!(resets >= 2, "every instance restarted ({resets})");
}

#[test]
fn time_difference_reward_against_the_reference_lap() {
    let sh = shared(|t| state(t).replace("kind = \"progress\"", "kind = \"time_difference\""));
    let mut env = Env::new(sh.clone(), 1).unwrap();
    env.reset(Some(1)).unwrap();
    // standing still loses v_ref·Δt per step against the reference
    let r = env.step([0.0, 0.0]).unwrap();
    assert!((r.reward + 20.0 * 0.05).abs() < 0.05, "{}", r.reward);
    // driving the baseline lap itself gains about nothing on average
    let ref_lap = sh.reference_lap_time_s();
    assert!(ref_lap > 15.0 && ref_lap < 40.0, "reference lap {ref_lap}");
}

#[test]
fn run_file_errors_name_the_field() {
    let err = |text: String, file: &str| {
        RunFile::from_toml_str(&text, Path::new(file)).unwrap_err().to_string()
    };
    let e = err(paper().replace("frame_stack = 4", "frame_stack = 0"), "configs/train/bad.toml");
    assert!(e.contains("bad.toml") && e.contains("env.frame_stack"), "{e}");
    let e = err(paper().replace("[reward]", "[reward]\nbonus = 3"), "x.toml");
    assert!(e.contains("unknown field") && e.contains("bonus"), "{e}");
    let e = err(paper().replace("observation = \"pixels\"", "observation = \"lidar\""), "x.toml");
    assert!(e.contains("lidar"), "{e}");
    let fraction = |t: String, f: f64| {
        t.replace("instances = 24", &format!("instances = 24\nfailure_start_fraction = {f}"))
    };
    let e = err(fraction(random_start(paper()), 1.5), "x.toml");
    assert!(e.contains("env.failure_start_fraction") && e.contains("[0, 1]"), "{e}");
    let e = err(fraction(paper(), 0.5), "x.toml");
    assert!(e.contains("env.failure_start_fraction") && e.contains("random"), "{e}");
}

/// State vectors, random starts on the oval, and `fraction` of the starts before recent failures
/// (up to 60 m).
fn failure_starts(fraction: f64) -> Arc<Shared> {
    shared(move |t| {
        state(random_start(t)).replace(
            "instances = 24",
            &format!(
                "instances = 24\nfailure_start_fraction = {fraction}\nfailure_start_lead_m = 60.0"
            ),
        )
    })
}

#[test]
fn failure_starts_begin_shortly_before_where_recent_episodes_failed() {
    let sh = failure_starts(1.0);
    let length = sh.track.length_m;
    let mut env = Env::new(sh.clone(), 0).unwrap();
    env.reset(Some(5)).unwrap();
    let mut failed = Vec::new();
    for _ in 0..4 {
        // full throttle, full left: off the road within seconds
        let (_, info, terminated) = run(&mut env, 2000, |_, _| [1.0, 1.0]);
        assert!(terminated && info.termination != Some(Termination::Finished));
        failed.push(info.sample.s_m);
        assert_eq!(env.core.failures_s_m().collect::<Vec<_>>(), failed);
        let (_, start) = env.reset(None).unwrap();
        // every start lies up to 60 m before one of the failures
        let before = |f: f64| (f - start.sample.s_m).rem_euclid(length);
        assert!(
            failed.iter().any(|&f| before(f) <= 60.0 + 1e-6),
            "start {} m, failures {failed:?}",
            start.sample.s_m
        );
    }
    // a seeded reset forgets them and starts as a fresh instance does
    let (_, a) = env.reset(Some(9)).unwrap();
    assert_eq!(env.core.failures_s_m().count(), 0);
    let (_, b) = Env::new(sh, 0).unwrap().reset(Some(9)).unwrap();
    assert_eq!(a.sample.s_m, b.sample.s_m);
    // a car that stops (low progress, by the stall rule) leaves no failure place
    let stall = shared(|t| {
        state(random_start(t))
            .replace("instances = 24", "instances = 24\nfailure_start_fraction = 1.0")
            .replace(
                "low_progress_steps = 500",
                "low_progress_steps = 500\nstall_speed_mps = 2.0\nstall_steps = 20",
            )
    });
    let mut stops = Env::new(stall, 0).unwrap();
    stops.reset(Some(5)).unwrap();
    let (_, info, _) = run(&mut stops, 2000, |_, _| [-1.0, 0.0]);
    assert_eq!(info.termination, Some(Termination::LowProgress));
    assert_eq!(stops.core.failures_s_m().count(), 0);
    // without the option nothing is remembered
    let mut off = Env::new(failure_starts(0.0), 0).unwrap();
    off.reset(Some(5)).unwrap();
    run(&mut off, 2000, |_, _| [1.0, 1.0]);
    assert_eq!(off.core.failures_s_m().count(), 0);
}

#[test]
fn a_restored_vec_env_keeps_its_failure_places() {
    let sh = failure_starts(0.5);
    // each instance steers hard one way for a while, so episodes fail on both sides of the snapshot
    let act = |t: usize, k: usize| [1.0, if (t / 30 + k).is_multiple_of(3) { 0.0 } else { 1.0 }];
    let mut a = VecEnv::new(sh.clone(), 3, 2).unwrap();
    a.reset(4).unwrap();
    for t in 0..300 {
        a.step(&(0..3).map(|k| act(t, k)).collect::<Vec<_>>()).unwrap();
    }
    let snap = a.snapshot();
    assert!(
        snap.instances.iter().any(|e| !e.failures_s_m.is_empty()),
        "failures before the snapshot"
    );
    let bytes = rmp_serde::to_vec_named(&snap).unwrap();
    let mut b = VecEnv::new(sh.clone(), 3, 1).unwrap();
    b.restore(&rmp_serde::from_slice(&bytes).unwrap()).unwrap();
    let ended = step_in_lockstep(&mut a, &mut b, 300..600, act);
    assert!(ended >= 3, "episodes ended after the snapshot: {ended}");
    assert_eq!(a.snapshot(), b.snapshot());
    // a saved failure place off the track is refused
    let mut bad = snap.clone();
    bad.instances[0].failures_s_m = vec![-5.0];
    let e = VecEnv::new(sh, 3, 1).unwrap().restore(&bad).unwrap_err().to_string();
    assert!(e.contains("failure places"), "{e}");
}

#[test]
fn episodes_are_recorded_as_csv_and_json() {
    let dir = std::env::temp_dir().join(format!("griplimit-rec-{}", std::process::id()));
    let sh = shared(|t| state(t).replace("max_steps = 6000", "max_steps = 20"));
    let mut env = Env::new(sh, 1).unwrap();
    env.core.record_to(Some(dir.clone()));
    env.reset(Some(1)).unwrap();
    run(&mut env, 50, |_, _| [0.5, 0.0]);
    let csv = std::fs::read_to_string(dir.join("episode_00000.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with("action_0,action_1,reward"), "{header}");
    assert_eq!(csv.lines().count(), 21);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("episode_00000.json")).unwrap())
            .unwrap();
    assert_eq!(json["truncated"], true);
    assert!(json["termination"].is_null());
    assert_eq!(json["steps"], 20);
    // the recording reads back as telemetry
    assert_eq!(griplimit::telemetry::read_csv(&dir.join("episode_00000.csv")).unwrap().len(), 20);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_car_that_stops_is_only_truncated_unless_the_stall_rule_is_on() {
    // a standing start, 5 s of part throttle, then full brakes: the car stops with a positive episode
    // reward, which the paper's low-progress rule never ends
    let standing = |t: String| state(t).replace("max_steps = 6000", "max_steps = 700");
    let drive_then_stop = |k: usize, _: &Env| if k < 100 { [0.3, 0.0] } else { [-1.0, 0.0] };
    let mut paper_env = Env::new(shared(standing), 1).unwrap();
    paper_env.reset(Some(3)).unwrap();
    let (rewards, info, terminated) = run(&mut paper_env, 800, drive_then_stop);
    assert!(
        !terminated && rewards.len() == 700,
        "the paper's rules, past their 500 steps: {:?}",
        info.termination
    );
    assert!(
        info.sample.speed_mps < 0.5 && info.episode.as_ref().unwrap().episode_return > 0.0,
        "{:?}",
        info.episode
    );
    // with the stall rule: 40 steps (2 s) below 1 m/s end it as low progress, with its reward
    let stall = |t: String| {
        standing(t).replace(
            "low_progress_steps = 500",
            "low_progress_steps = 500\nstall_speed_mps = 1.0\nstall_steps = 40",
        )
    };
    let sh = shared(stall);
    let mut env = Env::new(sh.clone(), 1).unwrap();
    env.reset(Some(3)).unwrap();
    let (rewards, info, terminated) = run(&mut env, 800, drive_then_stop);
    assert!(
        terminated && info.termination == Some(Termination::LowProgress),
        "{:?}",
        info.termination
    );
    assert!(rewards.len() > 140 && rewards.len() < 400, "ended after {} steps", rewards.len());
    assert!(
        (rewards.last().unwrap() - sh.reward.low_progress).abs() < 1.0,
        "last reward {}",
        rewards.last().unwrap()
    );
    // set half of it: an error naming both keys
    let e = RunFile::from_toml_str(
        &paper().replace("low_progress_steps = 500", "low_progress_steps = 500\nstall_steps = 40"),
        Path::new("configs/train/bad.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("reward.stall_speed_mps") && e.contains("stall_steps"),
        "{e}"
    );
}

#[test]
fn reset_with_a_seed_does_not_depend_on_earlier_episodes() {
    // Gymnasium's contract, and what an exact resume relies on: an instance that has driven
    // (and crashed) before replays a seeded episode bit for bit like a fresh one
    let sh = shared(|t| state(random_start(t)));
    let play = |env: &mut Env, seed: u64| {
        let (o0, _) = env.reset(Some(seed)).unwrap();
        let mut trace = vec![(o0, 0.0)];
        for k in 0..150 {
            let r = env.step([0.8, ((k as f64) * 0.07).sin() * 0.6]).unwrap();
            trace.push((r.observation, r.reward));
        }
        trace
    };
    let mut used = Env::new(sh.clone(), 0).unwrap();
    for s in [3, 4, 5] {
        play(&mut used, s);
    }
    let after = play(&mut used, 9);
    let fresh = play(&mut Env::new(sh, 0).unwrap(), 9);
    assert_eq!(after, fresh);
}

/// Steps two vec envs of 3 instances with the same actions over `steps`, asserting equal results
/// each step; returns the episodes that ended.
fn step_in_lockstep(
    a: &mut VecEnv,
    b: &mut VecEnv,
    steps: std::ops::Range<usize>,
    act: impl Fn(usize, usize) -> [f64; 2],
) -> usize {
    let mut ended = 0;
    for t in steps {
        let acts: Vec<_> = (0..3).map(|k| act(t, k)).collect();
        let (ra, rb) = (a.step(&acts).unwrap(), b.step(&acts).unwrap());
        ended += ra.iter().filter(|r| r.info.episode.is_some()).count();
        assert_eq!(ra, rb, "step {t}");
    }
    ended
}

#[test]
fn a_restored_vec_env_continues_exactly_like_the_original() {
    // pixels and random starts, episodes short enough that some end (and auto-reset) on both
    // sides of the snapshot
    let sh = shared(|t| random_start(t).replace("max_steps = 6000", "max_steps = 40"));
    let act = |t: usize, k: usize| [0.9 - 0.2 * k as f64, ((t as f64) * 0.21 + k as f64).sin()];
    let mut a = VecEnv::new(sh.clone(), 3, 2).unwrap();
    a.reset(11).unwrap();
    for t in 0..57 {
        a.step(&(0..3).map(|k| act(t, k)).collect::<Vec<_>>()).unwrap();
    }
    let snap = a.snapshot();
    // through MessagePack, as a checkpoint stores it
    let bytes = rmp_serde::to_vec_named(&snap).unwrap();
    let snap2: VecEnvSnapshot = rmp_serde::from_slice(&bytes).unwrap();
    assert_eq!(snap, snap2);
    let mut b = VecEnv::new(sh.clone(), 3, 1).unwrap();
    let obs = b.restore(&snap2).unwrap();
    let Observation::Pixels(p) = &obs[0] else { panic!() };
    assert_eq!(p.len(), 4 * 84 * 84);
    let ended = step_in_lockstep(&mut a, &mut b, 57..130, act);
    assert!(ended >= 3, "episodes ended after the snapshot: {ended}");
    // a snapshot of another run is refused with a clear error
    let mut c = VecEnv::new(sh, 2, 1).unwrap();
    let e = c.restore(&snap).unwrap_err().to_string();
    assert!(e.contains("3 instances saved, the run has 2"), "{e}");
}

#[test]
fn the_state_vector_previews_the_road_ahead_where_asked() {
    let preview =
        |t: String| state(t).replace("threads = 0", "threads = 0\nstate_preview_m = [50.0, 200.0]");
    let plain = shared(state);
    let sh = shared(preview);
    assert_eq!(plain.observation_space().shape, vec![28]);
    assert_eq!(sh.observation_space().shape, vec![32]);
    let obs = |sh: &Arc<Shared>, s_m: f64| {
        let mut core = griplimit::env::EnvCore::new(sh.clone(), 1);
        core.begin_episode(Some(1)).unwrap();
        core.sim.reset(griplimit::sim::StartState::at(s_m));
        match core.observation() {
            Observation::State(v) => v,
            o => panic!("{o:?}"),
        }
    };
    // 20 m into the main straight: 50 m ahead still straight, 200 m ahead in the 60 m left turn
    // (curvature 1/60 m, × 50 m); the oval is flat
    let (a, b) = (obs(&plain, 20.0), obs(&sh, 20.0));
    assert_eq!(&b[..28], &a[..], "the first 28 values are the SCR-like ones");
    assert!(b[28].abs() < 1e-3, "{b:?}");
    assert!((b[30] - 50.0 / 60.0).abs() < 0.02, "{b:?}");
    assert!(b[29].abs() < 1e-6 && b[31].abs() < 1e-6, "{b:?}");
    // a bad distance names the field
    let e = RunFile::from_toml_str(
        &state(paper()).replace("threads = 0", "threads = 0\nstate_preview_m = [50.0, -3.0]"),
        Path::new("configs/train/bad.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("env.state_preview_m[1]") && e.contains("(0, 1000]"),
        "{e}"
    );
    // a pixel policy reads no state vector, so there the preview is refused by name, except for
    // the asymmetric critic, whose state vector carries it
    let px = |t: String| {
        t.replace("tracks/brondehach.toml", "tracks/oval.toml")
            .replace("threads = 0", "threads = 0\nstate_preview_m = [50.0, 200.0]")
    };
    let e = RunFile::from_toml_str(&px(paper()), Path::new("configs/train/bad.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("env.state_preview_m") && e.contains("ppo.critic"),
        "{e}"
    );
    let asym = px(paper()).replace("[ppo]", "[ppo]\ncritic = \"state\"");
    let sh = RunFile::from_toml_str(&asym, Path::new("configs/train/asym.toml"))
        .unwrap()
        .shared()
        .unwrap();
    let mut core = griplimit::env::EnvCore::new(sh, 1);
    core.begin_episode(Some(1)).unwrap();
    core.sim.reset(griplimit::sim::StartState::at(20.0));
    let critic = core.critic_state().unwrap();
    assert_eq!(&critic[..], &b[..], "the critic's state vector with the preview");
}

#[test]
fn the_preview_sees_brondehach_crests() {
    let sh = shared(|t| {
        state(t)
            .replace("tracks/oval.toml", "tracks/brondehach.toml")
            .replace("threads = 0", "threads = 0\nstate_preview_m = [0.001]")
    });
    // along the lap the preview's vertical curvature takes both signs (crests and dips) and is
    // the road's own: the centreline path's value where the car is
    let c = griplimit::track::path::centreline(&sh.track, 2.5);
    let mut seen = (0.0f32, 0.0f32);
    for k in 0..40 {
        let s = k as f64 * sh.track.length_m / 40.0;
        let mut core = griplimit::env::EnvCore::new(sh.clone(), 1);
        core.begin_episode(Some(1)).unwrap();
        core.sim.reset(griplimit::sim::StartState::at(s));
        let Observation::State(v) = core.observation() else { panic!() };
        let i = ((core.sim.odometer.s_m / sh.track.length_m * c.s_m.len() as f64).round() as usize)
            % c.s_m.len();
        assert!((v[29] as f64 - 500.0 * c.vertical_curvature_1pm[i]).abs() < 1e-4, "{s}: {v:?}");
        seen = (seen.0.min(v[29]), seen.1.max(v[29]));
    }
    assert!(seen.0 < -0.1 && seen.1 > 0.1, "{seen:?}");
}

#[test]
fn qss_start_speeds_are_the_centreline_lap_speed_there() {
    use griplimit::track::path::centreline;
    use griplimit::vehicle::qss::{self, Envelope};
    let qss_starts = |fraction: f64| {
        shared(move |t| {
            state(random_start(t)).replace(
                "instances = 24",
                &format!("instances = 24\nstart_speed_qss_fraction = {fraction}"),
            )
        })
    };
    let sh = qss_starts(0.9);
    // the QSS lap on the centreline, solved here on a path of its own
    let env = Envelope::new(&sh.car, sh.track.spec.surfaces.road.friction, 9.81);
    let path = centreline(&sh.track, 2.5);
    let lap = qss::solve(&path, &env, qss::top_speed(&env));
    let qss_at = |s: f64| {
        let i = (0..path.track_s_m.len())
            .min_by(|&a, &b| {
                let d = |k: usize| (path.track_s_m[k] - s).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        lap.v_mps[i]
    };
    let (mut slowest, mut fastest) = (f64::INFINITY, 0.0_f64);
    let mut e = Env::new(sh.clone(), 0).unwrap();
    for seed in 0..24 {
        let (_, info) = e.reset(Some(seed)).unwrap();
        let (s, v) = (info.sample.s_m, info.sample.speed_mps);
        let want = 0.9 * qss_at(s);
        assert!(
            (v - want).abs() < 0.02 * want + 0.3,
            "start at {s:.1} m: {v:.2} m/s, want {want:.2}"
        );
        (slowest, fastest) = (slowest.min(v), fastest.max(v));
    }
    // the oval's straights are started far faster than its bends, and faster than 15 m/s
    assert!(fastest > slowest + 5.0 && slowest > 15.0, "{slowest:.1}..{fastest:.1} m/s");
    // without the option the starts are at start_speed_mps (20 m/s) where the baseline allows it
    let (_, info) = Env::new(qss_starts(0.0), 0).unwrap().reset(Some(3)).unwrap();
    assert!((info.sample.speed_mps - 20.0).abs() < 0.3, "{}", info.sample.speed_mps);
    // a line start is from rest: the option is refused there, and beyond 1
    let err =
        |text: String| RunFile::from_toml_str(&text, Path::new("x.toml")).unwrap_err().to_string();
    let with = |t: String, f: &str| {
        t.replace("instances = 24", &format!("instances = 24\nstart_speed_qss_fraction = {f}"))
    };
    let e = err(with(paper(), "0.9"));
    assert!(e.contains("env.start_speed_qss_fraction") && e.contains("random"), "{e}");
    let e = err(with(random_start(paper()), "1.5"));
    assert!(e.contains("env.start_speed_qss_fraction") && e.contains("[0, 1]"), "{e}");
}

#[test]
fn an_episode_of_two_laps_finishes_a_lap_later_and_its_second_lap_is_flying() {
    let one = shared(state);
    let two = shared(|t| state(t).replace("threads = 0", "threads = 0\nlaps = 2"));
    let length_m = one.track.length_m;
    let margin_m = one.env.finish_margin_m;
    assert_eq!(two.finish_distance_m(), 2.0 * length_m - margin_m);
    // the baseline driver from the line, the same in both: the one-lap episode finishes where the
    // two-lap one drives on
    let (mut a, mut b) = (Env::new(one.clone(), 1).unwrap(), Env::new(two.clone(), 1).unwrap());
    a.reset(Some(1)).unwrap();
    b.reset(Some(1)).unwrap();
    let mut driver = BaselineDriver::new(&one.track, &one.car, BaselineConfig::default(), 9.81);
    let mut samples = Vec::new();
    let mut first_lap_s = None;
    for _ in 0..6000 {
        let c = driver.act(&b.core.sim);
        let rb = b.step([c.throttle_brake(), c.steer]).unwrap();
        samples.push(rb.info.sample);
        if first_lap_s.is_none() {
            let ra = a.step([c.throttle_brake(), c.steer]).unwrap();
            assert_eq!(ra.info.sample, rb.info.sample);
            if let Some(ep) = ra.info.episode {
                assert_eq!(ep.termination, Some(Termination::Finished));
                first_lap_s = ep.lap_time_s;
                assert!(rb.info.episode.is_none(), "the two-lap episode drives on");
            }
        }
        if let Some(ep) = rb.info.episode {
            assert_eq!(ep.termination, Some(Termination::Finished), "{ep:?}");
            assert!(ep.distance_m > 2.0 * length_m - margin_m, "{ep:?}");
            break;
        }
    }
    let first_lap_s = first_lap_s.expect("the one-lap episode finished");
    let total_s = samples.last().unwrap().time_s;
    assert!(b.core.sim.odometer.distance_m > 2.0 * length_m - margin_m, "{total_s}");
    // the second lap, from where the first finished, is a flying one: faster than the first from
    // rest, and with it the whole episode to within a step
    let lap = griplimit::telemetry::lap_between(&samples, length_m - margin_m, length_m).unwrap();
    assert!(lap.lap_time_s < first_lap_s - 0.5, "{lap:?} vs {first_lap_s}");
    let dt_s = one.sim.control_dt_s();
    assert!((first_lap_s + lap.lap_time_s - total_s).abs() < 2.0 * dt_s, "{lap:?} {total_s}");
    assert_eq!(lap.damage_added, 0.0);
    // no laps is refused by name
    let e = RunFile::from_toml_str(
        &state(paper()).replace("threads = 0", "threads = 0\nlaps = 0"),
        Path::new("configs/train/bad.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("bad.toml") && e.contains("env.laps"), "{e}");
}
