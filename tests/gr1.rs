//! The symbolic solver against the independent brute-force solver on random small specs, and
//! every extracted strategy against the independent explicit checker.

use proptest::prelude::*;
use specrepair::gr1::explicit::Explicit;
use specrepair::gr1::{self, Options, Outcome, Reordering, Semantics};
use specrepair::spec::{Expr, Spec, slugsin};

/// A random formula over the given (name, may-be-primed) variables.
fn expr(vars: Vec<(String, bool)>) -> impl Strategy<Value = Expr> {
    let leaf = prop_oneof![
        1 => Just(Expr::True),
        1 => Just(Expr::False),
        6 => proptest::sample::select(vars).prop_flat_map(|(n, primable)| {
            (Just(n), if primable { any::<bool>().boxed() } else { Just(false).boxed() })
        }).prop_map(|(name, next)| Expr::Var { name, next }),
    ];
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(Expr::not),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a.and(b)),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a.or(b)),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| a.xor(b)),
            (inner.clone(), inner).prop_map(|(a, b)| Expr::Memory(vec![a, b.or(Expr::Recall(0))])),
        ]
    })
}

fn spec() -> impl Strategy<Value = Spec> {
    (1usize..=2, 1usize..=2)
        .prop_flat_map(|(ni, no)| {
            let ins: Vec<String> = (0..ni).map(|k| format!("x{k}")).collect();
            let outs: Vec<String> = (0..no).map(|k| format!("y{k}")).collect();
            let pre_in: Vec<(String, bool)> = ins.iter().map(|n| (n.clone(), false)).collect();
            let pre_all: Vec<(String, bool)> = ins.iter().chain(&outs).map(|n| (n.clone(), false)).collect();
            let env_t: Vec<(String, bool)> = ins
                .iter()
                .map(|n| (n.clone(), true))
                .chain(outs.iter().map(|n| (n.clone(), false)))
                .collect();
            let all: Vec<(String, bool)> = ins.iter().chain(&outs).map(|n| (n.clone(), true)).collect();
            (
                Just(ins),
                Just(outs),
                proptest::collection::vec(expr(pre_in), 0..=1),
                proptest::collection::vec(expr(pre_all), 0..=1),
                proptest::collection::vec(expr(env_t.clone()), 0..=2),
                proptest::collection::vec(expr(all.clone()), 0..=2),
                proptest::collection::vec(expr(env_t), 0..=2),
                proptest::collection::vec(expr(all), 0..=2),
            )
                .prop_map(
                    |(inputs, outputs, env_init, sys_init, env_trans, sys_trans, env_liveness, sys_liveness)| Spec {
                        inputs,
                        outputs,
                        env_init,
                        sys_init,
                        env_trans,
                        sys_trans,
                        env_liveness,
                        sys_liveness,
                        declared: Vec::new(),
                    },
                )
        })
        // Half of the specs declare their outputs first (slugs then lists and picks variables in
        // that order).
        .prop_flat_map(|s| (Just(s), any::<bool>()))
        .prop_map(|(mut s, outputs_first)| {
            if outputs_first {
                s.declared = s.outputs.iter().chain(&s.inputs).cloned().collect();
            }
            s
        })
}

fn check_one(s: &Spec, semantics: Semantics, cooperative: bool) -> Result<(), TestCaseError> {
    // The random specs are too small for automatic sifting; forcing it checks that
    // reordering a manager that holds live functions changes no verdict or strategy.
    for reordering in [Reordering::Auto, Reordering::Always] {
        check_with(s, semantics, cooperative, reordering)?;
    }
    Ok(())
}

fn check_with(s: &Spec, semantics: Semantics, cooperative: bool, reordering: Reordering) -> Result<(), TestCaseError> {
    let ex = Explicit::new(s).expect("small spec");
    let opts = Options {
        semantics,
        cooperative,
        reordering,
        // With forced sifting, also one cluster per line of ρe (the random relations are too
        // small to be split by the default cluster size).
        cluster_nodes: if reordering == Reordering::Always {
            0
        } else {
            gr1::CLUSTER_NODES
        },
        // Small as they are, the random specs are enumerated too (the cross-check below).
        enumerate_min_variables: 0,
        ..Options::default()
    };
    let out = gr1::synthesize(s, &opts);
    let text = slugsin::write(s);
    // The verdict-only path (early stops, no strategy data) must agree.
    prop_assert_eq!(
        gr1::realizable(s, &opts).ok(),
        out.verdict(),
        "realizable() disagrees\n{}",
        text
    );
    // The random specs are small enough for the enumerated solver: the symbolic one must
    // give the same verdict and, node for node, the same strategy.
    let symbolic = Options {
        enumerate: false,
        ..opts.clone()
    };
    let sym = gr1::synthesize(s, &symbolic);
    prop_assert_eq!(
        sym.verdict(),
        out.verdict(),
        "enumerated and symbolic disagree\n{}",
        text
    );
    prop_assert_eq!(
        gr1::realizable(s, &symbolic).ok(),
        out.verdict(),
        "symbolic realizable()\n{}",
        text
    );
    if let (Outcome::Realizable(a), Outcome::Realizable(b)) = (&out, &sym) {
        let (a, b) = (a.strategy().expect("no budget"), b.strategy().expect("no budget"));
        prop_assert_eq!(a.to_slugs_text(), b.to_slugs_text(), "strategies differ\n{}", text);
    }
    match &out {
        Outcome::Realizable(solved) => {
            let st = solved.strategy().expect("no budget in tests");
            if let Err(e) = ex.check(&st, semantics) {
                return Err(TestCaseError::fail(format!("{e}\n{text}\n{}", st.to_slugs_text())));
            }
        }
        Outcome::Unrealizable(solved) => {
            if !cooperative {
                prop_assert!(
                    solved.environment_wins().expect("no budget"),
                    "env fixpoint disagrees\n{text}"
                );
                let cs = solved.counterstrategy().expect("no budget");
                // The environment never cheats: every edge into a non-deadlock node is allowed
                // by both transition relations (the system's replies are legal ones).
                let idx = s.variable_index();
                let holds = |es: &[Expr], a: &[bool], b: &[bool]| es.iter().all(|e| gr1::explicit::eval(e, &idx, a, b));
                for n in &cs.nodes {
                    for &t in &n.succ {
                        let m = &cs.nodes[t];
                        if !m.deadlock {
                            prop_assert!(holds(&s.env_trans, &n.state, &m.state), "env cheats\n{text}");
                            prop_assert!(holds(&s.sys_trans, &n.state, &m.state), "illegal system reply\n{text}");
                        }
                    }
                }
            }
        }
        Outcome::BudgetExceeded { .. } => return Err(TestCaseError::fail("budget exceeded")),
    }
    if !cooperative {
        let brute = ex.realizable(semantics).expect("small spec");
        prop_assert_eq!(
            out.verdict(),
            Some(brute),
            "symbolic and brute force disagree\n{}",
            text
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn symbolic_agrees_with_brute_force_and_strategies_check(s in spec()) {
        for sem in [Semantics::Standard, Semantics::Robotics] {
            check_one(&s, sem, false)?;
        }
    }

    #[test]
    fn cooperative_strategies_check(s in spec()) {
        for sem in [Semantics::Standard, Semantics::Robotics] {
            check_one(&s, sem, true)?;
        }
    }

    /// `Game::cox` works on the relations split into state invariants and the rest; it must
    /// equal `∀x'. ρe → ∃y'. ρs ∧ T` on the whole relations, for any `T`.
    #[test]
    fn cooperative_never_wins_where_standard_loses(s in spec()) {
        for sem in [Semantics::Standard, Semantics::Robotics] {
            let std = gr1::synthesize(&s, &Options { semantics: sem, ..Options::default() }).verdict();
            let coop = gr1::synthesize(&s, &Options { semantics: sem, cooperative: true, ..Options::default() }).verdict();
            if std == Some(false) {
                prop_assert_eq!(coop, Some(false));
            }
        }
    }
}

/// Data-driven: small hand-written specs with known verdicts (standard, robotics).
#[test]
fn known_verdicts() {
    let cases: &[(&str, bool, bool)] = &[
        // The system copies the input: realizable (Mealy).
        ("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n! ^ x' y'\n", true, true),
        // The system must predict the input: unrealizable.
        ("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n! ^ x' y\n", false, false),
        // Robotics semantics: the initial output must be right for every admissible start.
        ("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n! ^ x y\n", true, false),
        // A goal the environment can block forever unless it must visit x.
        ("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_LIVENESS]\nx\n", false, false),
        (
            "[INPUT]\nx\n[OUTPUT]\ny\n[ENV_LIVENESS]\nx\n[SYS_LIVENESS]\nx\n",
            true,
            true,
        ),
        // An empty specification is realizable.
        ("[INPUT]\n[OUTPUT]\n", true, true),
        // An unsatisfiable system transition relation.
        ("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n0\n", false, false),
        // Unsatisfiable assumptions make everything realizable.
        ("[INPUT]\nx\n[OUTPUT]\ny\n[ENV_TRANS]\n0\n[SYS_TRANS]\n0\n", true, true),
    ];
    for (text, std, rob) in cases {
        let s = slugsin::parse(text).unwrap();
        for (sem, want) in [(Semantics::Standard, *std), (Semantics::Robotics, *rob)] {
            let got = gr1::synthesize(
                &s,
                &Options {
                    semantics: sem,
                    ..Options::default()
                },
            )
            .verdict();
            assert_eq!(got, Some(want), "{sem:?} on\n{text}");
            assert_eq!(
                Explicit::new(&s).unwrap().realizable(sem),
                Some(want),
                "brute force {sem:?} on\n{text}"
            );
        }
    }
}

/// Budgets are outcomes: a tiny node table gives BudgetExceeded, not a crash.
#[test]
fn budget_exceeded_is_an_outcome() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/slugs/benchmarks/cinderella_stepmother_n5c2_6_by_4.slugsin"
    );
    let s = slugsin::parse(&std::fs::read_to_string(path).unwrap()).unwrap();
    let tiny = gr1::synthesize(
        &s,
        &Options {
            node_limit: 2000,
            ..Options::default()
        },
    );
    assert!(matches!(
        tiny,
        Outcome::BudgetExceeded {
            exceeded: gr1::Exceeded::Nodes,
            ..
        }
    ));
    let quick = gr1::synthesize(
        &s,
        &Options {
            time_limit: Some(std::time::Duration::from_micros(1)),
            ..Options::default()
        },
    );
    assert!(matches!(
        quick,
        Outcome::BudgetExceeded {
            exceeded: gr1::Exceeded::Time,
            ..
        }
    ));
}

/// `Options::cancel` stops a solve as its time limit does: set before the solve, or from
/// another thread while a long one runs (moving_obstacle 64x64_27 takes about 8 s).
#[test]
fn cancel_interrupts_a_solve() {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    let read = |name: &str| {
        let path = format!("{}/tests/data/slugs/benchmarks/{name}", env!("CARGO_MANIFEST_DIR"));
        slugsin::parse(&std::fs::read_to_string(path).unwrap()).unwrap()
    };
    let small = read("cinderella_stepmother_n5c2_6_by_4.slugsin");
    let cancel = Arc::new(AtomicBool::new(true));
    let opts = Options {
        cancel: Some(Arc::clone(&cancel)),
        ..Options::default()
    };
    let cancelled = gr1::synthesize(&small, &opts);
    assert!(matches!(
        cancelled,
        Outcome::BudgetExceeded {
            exceeded: gr1::Exceeded::Time,
            ..
        }
    ));
    assert_eq!(gr1::realizable(&small, &opts), Err(gr1::Exceeded::Time));
    cancel.store(false, Ordering::Relaxed);
    assert!(gr1::synthesize(&small, &opts).verdict().is_some());
    // From another thread, mid-solve.
    let big = read("moving_obstacle_64x64_27glitches.slugsin");
    let setter = {
        let cancel = Arc::clone(&cancel);
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(100));
            cancel.store(true, Ordering::Relaxed);
        })
    };
    assert_eq!(gr1::realizable(&big, &opts), Err(gr1::Exceeded::Time));
    setter.join().unwrap();
}
