//! The learner's parts that do not need a network: GAE, the learning-rate schedule, TensorBoard files.

use griplimit::ppo::gae::gae;
use griplimit::train::tensorboard::{EventWriter, crc32c, read_scalars};

#[test]
fn gae_matches_a_hand_computed_example() {
    // one env, three steps, the episode ends at step 1
    let (adv, ret) = gae(&[1.0, 0.0, 2.0], &[0.5, 0.4, 0.3], &[0.0, 1.0, 0.0], &[0.7], 1, 0.9, 0.8);
    // t=2: δ = 2 + 0.9·0.7 − 0.3 = 2.33
    // t=1: δ = 0 − 0.4 (done: no bootstrap) = −0.4
    // t=0: δ = 1 + 0.9·0.4 − 0.5 = 0.86; A = 0.86 + 0.9·0.8·(−0.4) = 0.572
    let want = [0.572, -0.4, 2.33];
    for (a, w) in adv.iter().zip(want) {
        assert!((a - w).abs() < 1e-6, "{adv:?}");
    }
    let want_ret = [1.072, 0.0, 2.63];
    for (r, w) in ret.iter().zip(want_ret) {
        assert!((r - w).abs() < 1e-6, "{ret:?}");
    }
}

#[test]
fn gae_keeps_environments_apart() {
    // two envs interleaved step-major: each equals its own single-env result
    let (adv, _) = gae(
        &[1.0, 5.0, 0.0, 6.0, 2.0, 7.0],
        &[0.5, 1.0, 0.4, 2.0, 0.3, 3.0],
        &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
        &[0.7, 9.0],
        2,
        0.9,
        0.8,
    );
    let (a0, _) = gae(&[1.0, 0.0, 2.0], &[0.5, 0.4, 0.3], &[0.0, 1.0, 0.0], &[0.7], 1, 0.9, 0.8);
    let (a1, _) = gae(&[5.0, 6.0, 7.0], &[1.0, 2.0, 3.0], &[0.0, 0.0, 1.0], &[9.0], 1, 0.9, 0.8);
    for t in 0..3 {
        assert!((adv[2 * t] - a0[t]).abs() < 1e-6 && (adv[2 * t + 1] - a1[t]).abs() < 1e-6);
    }
}

#[test]
fn crc32c_known_value() {
    // RFC 3720 test vector: 32 bytes of zeros
    assert_eq!(crc32c(&[0u8; 32]), 0x8A91_36AA);
    assert_eq!(crc32c(b"123456789"), 0xE306_9283);
}

#[test]
fn tensorboard_events_round_trip() {
    let dir = std::env::temp_dir().join(format!("griplimit-tb-{}", std::process::id()));
    {
        let mut w = EventWriter::open(&dir).unwrap();
        w.scalars(10, &[("charts/episodic_return", 1.5), ("losses/approx_kl", 0.01)]).unwrap();
        w.scalars(20, &[("charts/episodic_return", 2.5)]).unwrap();
        w.flush().unwrap();
    }
    {
        // reopening appends to the same file
        let mut w = EventWriter::open(&dir).unwrap();
        w.scalars(30, &[("charts/episodic_return", 3.5)]).unwrap();
        w.flush().unwrap();
    }
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(files.len(), 1);
    let ev = read_scalars(&files[0]).unwrap();
    let ret: Vec<(u64, f32)> =
        ev.iter().filter(|e| e.1 == "charts/episodic_return").map(|e| (e.0, e.2)).collect();
    assert_eq!(ret, vec![(10, 1.5), (20, 2.5), (30, 3.5)]);
    // a flipped byte is detected
    let mut bytes = std::fs::read(&files[0]).unwrap();
    let n = bytes.len();
    bytes[n - 6] ^= 0x40;
    std::fs::write(&files[0], &bytes).unwrap();
    assert!(read_scalars(&files[0]).is_err());
    std::fs::remove_dir_all(&dir).ok();
}
