//! H and C together: generated code (specialised and parametrised) versus the numeric
//! reference, for the paper's robot and the KUKA iiwa (fixed base); the 7-DOF free-floating
//! arm (with and without `angle_tolerance`) against `FastFreeFloating`.
//!
//! H and the bias `C q̇ + g` (`<model>/H+bias`): the fused `mass_and_bias` against the
//! separate `mass_matrix` and `inverse_dynamics` at `q̈ = 0`, each alone too, next to
//! `mass_and_coriolis`, for the iiwa with gravity, the 7-DOF free-floating arm and the
//! paper's robot.
//!
//! Run: `cargo bench -p fxt-tests --bench dynamics` (`-- bias` for the bias groups)

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fxt_control::Dynamics;
use fxt_reference::{Attitude, BaseKind, ReferenceModel};
use fxt_verify::timing::sample_states;
use std::path::PathBuf;

fn bench_model<M: Dynamics<N>, P: Dynamics<N>, const N: usize>(
    c: &mut Criterion,
    name: &str,
    specialized: &M,
    parametric: &P,
    reference: &ReferenceModel,
) {
    let states = sample_states::<N>(64, 1);
    let mut g = c.benchmark_group(format!("{name}/H+C"));
    let mut i = 0usize;
    g.bench_function("generated_specialized", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd) = &states[i];
            black_box(specialized.mass_and_coriolis(black_box(q), black_box(qd)))
        })
    });
    g.bench_function("generated_parametric", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd) = &states[i];
            black_box(parametric.mass_and_coriolis(black_box(q), black_box(qd)))
        })
    });
    g.bench_function("numeric_reference", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd) = &states[i];
            let h = reference.mass_matrix(black_box(q));
            let c = reference.coriolis_matrix(black_box(q), black_box(qd));
            black_box((h, c))
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let paper = ReferenceModel::from_urdf_file(
        root.join("../model/paper_robot.urdf"),
        BaseKind::FreeFloating {
            attitude: Attitude::Actuated,
        },
    )
    .expect("paper robot");
    bench_model::<_, _, 3>(
        c,
        "paper_robot",
        &fxt_generated::paper_robot::Specialized,
        &fxt_generated::paper_robot::Model::default(),
        &paper,
    );
    let iiwa = ReferenceModel::from_urdf_file(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/spart/kuka_iiwa.urdf"),
        BaseKind::Fixed { gravity: None },
    )
    .expect("iiwa");
    bench_model::<_, _, 7>(
        c,
        "iiwa",
        &fxt_tests::iiwa::Specialized,
        &fxt_tests::iiwa::Model::default(),
        &iiwa,
    );
}

fn bench_free_floating(c: &mut Criterion) {
    use fxt_reference::FastFreeFloating;
    let r = ReferenceModel::from_urdf_file(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("models/spart/floating_7dof_manipulator.urdf"),
        BaseKind::FreeFloating {
            attitude: Attitude::Free,
        },
    )
    .expect("floating_7dof");
    let mut fast = FastFreeFloating::new(&r).expect("spatial free-floating");
    let states = sample_states::<7>(64, 1);
    let mut g = c.benchmark_group("floating_7dof/H+C");
    let mut i = 0usize;
    let m = fxt_tests::floating_7dof::Specialized;
    g.bench_function("generated_specialized", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd) = &states[i];
            black_box(m.mass_and_coriolis(black_box(q), black_box(qd)))
        })
    });
    let (mut h, mut cm) = (
        nalgebra::DMatrix::zeros(7, 7),
        nalgebra::DMatrix::zeros(7, 7),
    );
    g.bench_function("fast_numeric", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd) = &states[i];
            fast.mass_and_coriolis(black_box(q), black_box(qd), &mut h, &mut cm);
            black_box((&h, &cm));
        })
    });
    // The same arm with the file's rounded π/2 and π read as exact (manifest
    // `angle_tolerance = 1e-5`); the numeric code does the same work on either model.
    let snapped = fxt_tests::floating_7dof_snapped::Specialized;
    g.bench_function("generated_specialized_angle_tolerance", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd) = &states[i];
            black_box(snapped.mass_and_coriolis(black_box(q), black_box(qd)))
        })
    });
    // The same generated code without the run-time AVX2 dispatch (the SSE2 baseline
    // that a CPU without AVX2 runs; see `fxt_control::cpu`).
    g.bench_function("generated_specialized_baseline_isa", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            let (q, qd) = &states[i];
            black_box(m.mass_and_coriolis_baseline(black_box(q), black_box(qd)))
        })
    });
    g.finish();
}

/// `<name>/H+bias`: the fused `mass_and_bias` of `m`, the separate calls it replaces
/// (`mass_matrix` then `inverse_dynamics` at `q̈ = 0`), each of them alone, and
/// `mass_and_coriolis`, on the same states.
fn bench_mass_and_bias<M: Dynamics<N>, const N: usize>(c: &mut Criterion, name: &str, m: &M) {
    let states = sample_states::<N>(64, 1);
    let zero = [0.0; N];
    let mut g = c.benchmark_group(format!("{name}/H+bias"));
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % states.len();
        &states[i]
    };
    g.bench_function("mass_and_bias", |b| {
        b.iter(|| {
            let (q, qd) = next();
            black_box(m.mass_and_bias(black_box(q), black_box(qd)))
        })
    });
    g.bench_function("mass_matrix+inverse_dynamics_qdd0", |b| {
        b.iter(|| {
            let (q, qd) = next();
            let h = m.mass_matrix(black_box(q));
            let bias = m.inverse_dynamics(black_box(q), black_box(qd), black_box(&zero));
            black_box((h, bias))
        })
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| black_box(m.mass_matrix(black_box(&next().0))))
    });
    g.bench_function("inverse_dynamics_qdd0", |b| {
        b.iter(|| {
            let (q, qd) = next();
            black_box(m.inverse_dynamics(black_box(q), black_box(qd), black_box(&zero)))
        })
    });
    g.bench_function("mass_and_coriolis", |b| {
        b.iter(|| {
            let (q, qd) = next();
            black_box(m.mass_and_coriolis(black_box(q), black_box(qd)))
        })
    });
    g.finish();
}

fn bench_bias(c: &mut Criterion) {
    bench_mass_and_bias::<_, 7>(c, "iiwa_gravity", &fxt_tests::iiwa_gravity::Specialized);
    bench_mass_and_bias::<_, 7>(c, "floating_7dof", &fxt_tests::floating_7dof::Specialized);
    bench_mass_and_bias::<_, 3>(c, "paper_robot", &fxt_generated::paper_robot::Specialized);
}

criterion_group! {
    name = group;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = benches, bench_free_floating, bench_bias
}
criterion_main!(group);
