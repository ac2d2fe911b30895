use specrepair::{
    gr1,
    language::{Command, Target},
    repair,
    world::{Atom, World},
};
use std::time::Instant;
fn main() {
    let n = 16;
    let mut t = String::from("name = \"chain\"\nrobot = \"m0\"\n");
    for i in 0..n {
        t.push_str(&format!(
            "[[region]]\nid = \"m{i}\"\nname = \"module {i}\"\nposition_iss = [{}.0, 0.0, 0.0]\n",
            6 * i
        ));
    }
    let mut w = World::from_toml(&t).unwrap();
    for i in 0..n - 1 {
        if i != n / 2 {
            w.add_fact(&Atom::connected(format!("m{i}"), format!("m{}", i + 1)).holds())
                .unwrap();
        }
    }
    let task = repair::Task {
        command: Command::GoTo(Target::Region(format!("m{}", n - 1))),
        avoid: vec![],
    };
    for coop in [false, true] {
        let s = repair::spec_for(&w, "m0", &task);
        let t0 = Instant::now();
        let r = gr1::realizable(
            &s,
            &gr1::Options {
                cooperative: coop,
                semantics: gr1::Semantics::Robotics,
                ..Default::default()
            },
        );
        println!("chain coop={coop}: {r:?} {:.1} ms", t0.elapsed().as_secs_f64() * 1e3);
        let w2 = w
            .with_fact(&Atom::connected(format!("m{}", n / 2), format!("m{}", n / 2 + 1)).holds())
            .unwrap();
        let s = repair::spec_for(&w2, "m0", &task);
        let t0 = Instant::now();
        let r = gr1::realizable(
            &s,
            &gr1::Options {
                cooperative: coop,
                semantics: gr1::Semantics::Robotics,
                ..Default::default()
            },
        );
        println!(
            "fixed chain coop={coop}: {r:?} {:.1} ms",
            t0.elapsed().as_secs_f64() * 1e3
        );
    }
}
