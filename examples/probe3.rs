use specrepair::{
    gr1,
    language::{Command, Target},
    repair,
    world::World,
};
use std::time::Instant;
fn main() {
    let w = World::load("specs/worlds/kibo-harmony-columbus.toml").unwrap();
    let task = repair::Task {
        command: Command::GoTo(Target::Region("columbus".into())),
        avoid: vec![],
    };
    let s = repair::spec_for(&w, "kibo", &task);
    let t = Instant::now();
    for _ in 0..20 {
        let _ = gr1::realizable(&s, &repair::solver_options());
    }
    println!(
        "3 regions: {:.3} ms per synthesis",
        t.elapsed().as_secs_f64() * 1e3 / 20.0
    );
}
