//! The Bayesian-regularized network against the thesis: the 1-1-1 example of Tab. 4.7
//! (from its initial weights, λ = 20 held constant, shared/seed/ERRATA.md) and the
//! effective number of parameters of Tab. 4.8.

use crate::common::root;

use pmm::devices::network::{train, Damping, Mlp, TrainOptions};
use rand::SeedableRng;

/// The example's data: j and the propeller's measured k_t (Tab. 4.2, the Ka4-70
/// propeller in the 19A nozzle), read from the reference table.
fn data() -> (Vec<Vec<f64>>, Vec<f64>) {
    let names = ["J".to_string(), "kt_propeller_exp".to_string()];
    let t = pmm::ingest::read_table(
        &root().join("../shared/reference/ka470-open-water.csv"),
        &names,
    )
    .unwrap();
    let x = t.columns[0].iter().map(|v| vec![*v]).collect();
    (x, t.columns[1].clone())
}

#[test]
fn table_4_7_is_reproduced() {
    let text = std::fs::read_to_string(
        root().join("../shared/reference/bayesian-regularization-trace.csv"),
    )
    .unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    let (x, t) = data();
    let net = Mlp {
        sizes: vec![1, 1, 1],
        weights: vec![-0.125, 0.451, 0.232, 0.099],
    };
    let opts = TrainOptions {
        iterations: 200,
        damping: Damping::Constant(20.0),
        tolerance: 0.0,
    };
    let tr = train(&net, &x, &t, &opts).unwrap();
    assert_eq!(tr.trace.len(), 200);
    // docs/devices.md's figures, as it shows them: iterations 1, 100 and 200.
    let w = |it: usize| -> Vec<String> {
        let s = &tr.trace[it - 1];
        let mut v: Vec<String> = s.weights.iter().map(|w| format!("{w:.4}")).collect();
        v.extend([
            format!("{:.3}", s.alpha),
            format!("{:.2}", s.beta),
            format!("{:.3}", s.gamma),
        ]);
        v
    };
    assert_eq!(w(1)[4], "7.076");
    assert_eq!(
        w(100),
        ["-0.7432", "0.7279", "1.0143", "0.0400", "0.721", "4625.53", "3.048"]
    );
    assert_eq!(
        w(200)[..5],
        ["-0.7424", "0.7280", "1.0156", "0.0391", "0.721"]
    );
    for row in &rows {
        let it = row[0] as usize;
        let s = &tr.trace[it - 1];
        assert_eq!(s.iteration, it);
        println!(
            "{it:>4}: w {:?} α {:.3} β {:.3} γ {:.3}   table {:?}",
            s.weights
                .iter()
                .map(|w| (w * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            s.alpha,
            s.beta,
            s.gamma,
            &row[1..]
        );
        if it >= 100 {
            for k in 0..4 {
                assert!(
                    (s.weights[k] - row[1 + k]).abs() <= 0.0015,
                    "it {it} w{k}: {} vs {}",
                    s.weights[k],
                    row[1 + k]
                );
            }
            assert!((s.alpha - row[5]).abs() <= 0.0015, "it {it} α {}", s.alpha);
            assert!((s.gamma - row[7]).abs() <= 0.0015, "it {it} γ {}", s.gamma);
            // β = (N − γ)/(2 E_D) is large (E_D ~ 1e-4): 3 significant decimals of its
            // relative value.
            assert!(
                ((s.beta - row[6]) / row[6]).abs() <= 5e-4,
                "it {it} β {}",
                s.beta
            );
        }
    }
}

#[test]
fn effective_parameters_stay_near_three() {
    // Tab. 4.8: γ = 3.047 (1 node), 3.106 (5), 3.112 (10), 3.117 (50), 3.118 (100).
    let (x, t) = data();
    // docs/devices.md shows pmm's γ: 3.047, 3.106, 3.112, 3.118 and 3.118.
    let shown = ["3.047", "3.106", "3.112", "3.118", "3.118"];
    for ((nodes, table), shown) in [
        (1usize, 3.047),
        (5, 3.106),
        (10, 3.112),
        (50, 3.117),
        (100, 3.118),
    ]
    .into_iter()
    .zip(shown)
    {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let net = Mlp::random(&[1, nodes, 1], &mut rng).unwrap();
        let tr = train(
            &net,
            &x,
            &t,
            &TrainOptions {
                iterations: 2000,
                ..TrainOptions::default()
            },
        )
        .unwrap();
        let g = tr.trace.last().unwrap().gamma;
        println!(
            "{nodes:>4} nodes, l = {}: γ = {g:.3} after {} iterations ({})",
            net.len(),
            tr.trace.len(),
            tr.stop
        );
        assert_eq!(format!("{g:.3}"), shown, "{nodes} nodes");
        assert!(
            (g - table).abs() <= 0.002,
            "{nodes} nodes: γ = {g}, Tab. 4.8 {table}"
        );
    }
}
