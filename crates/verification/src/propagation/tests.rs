//! The propagation cases at smoke size, and the contact and resume checks that run on
//! their models.

mod vertex_tests {
    use super::super::*;

    /// Run `case` at each of `edges`, print its summary and its regime (`regime` says
    /// it and whether it is the vertex's), check its volume balance to 1e-6; the errors
    /// over the last 80 %.
    fn smoke<const N: usize>(
        case: fn(f64) -> PropagationCase,
        edges: [f64; N],
        regime: fn(&PropagationCase) -> (String, bool),
    ) -> [Errors; N] {
        edges.map(|edge| {
            let case = case(edge);
            let (said, in_vertex) = regime(&case);
            let run = case.run().unwrap();
            let e = run.errors(0.2);
            let last = run.samples.last().unwrap();
            println!(
                "{:?}, edge {edge} m, {said}: {} blocks, L {:.4} m (broken {:.4}, ref {:.4}), w0 {:.3e} m (ref {:.3e}), p_net {:.3} MPa (ref {:.3}); last 80 %: L within {:.1} %, w0 within {:.1} %, net pressure within {:.1} %, balance {:.1e}",
                case.geometry,
                run.blocks,
                last.length,
                last.broken_length,
                last.reference.length,
                last.opening,
                last.reference.opening_centre,
                (last.pressure - case.confining) / 1e6,
                last.reference_net_pressure.unwrap_or(f64::NAN) / 1e6,
                100.0 * e.length,
                100.0 * e.opening,
                100.0 * e.net_pressure,
                e.balance
            );
            assert!(in_vertex);
            assert!(e.balance <= 1e-6);
            e
        })
    }

    /// `t / t_mk` at 10 s of a radial case, and whether it is in the toughness vertex
    /// (`toughness`: above 2.6e6) or the viscosity vertex (below 0.045).
    fn t_mk_regime(case: &PropagationCase, toughness: bool) -> (String, bool) {
        let tau = case.regime_time().unwrap();
        let in_vertex = if toughness { tau > 2.6e6 } else { tau < 0.045 };
        (format!("t / t_mk = {tau:.2e} at 10 s"), in_vertex)
    }

    /// Growth by toughness on the reference assembly at `edges` (m): the apparent
    /// toughness `2 p_net sqrt(R / pi)` where R grew within 15 % of K_Ic at each; the
    /// volume balance to 1e-6.
    fn growth_honours_k_ic(edges: &[f64]) {
        let runs = cases::growth_runs(edges, false).unwrap();
        let rows = cases::growth_rows(&runs);
        for r in &rows {
            println!("{r}");
        }
        for (_, run) in &runs {
            let b = run.samples.iter().fold(0.0f64, |m, s| m.max(s.balance));
            assert!(b <= 1e-6, "balance {b}");
        }
        assert!(rows.iter().all(|r| r.pass()));
    }

    /// [`growth_honours_k_ic`] on 0.2 m blocks (5 across the final radius, the reference
    /// model's size). Measured: 1.53 MPa m^0.5.
    #[test]
    fn growth_by_toughness_honours_k_ic_on_0_2_m_blocks() {
        growth_honours_k_ic(&[0.2]);
    }

    /// [`growth_honours_k_ic`] at two smoke sizes, 0.2 and 0.1 m blocks (5 and 10 across
    /// the final radius): mesh objectivity. Measured: 1.53 and 1.42 MPa m^0.5
    /// (strength-only growth on the same models, `blockfrac verify --full`: 1.32 and
    /// 0.82).
    #[test]
    #[ignore = "about 80 s: cargo test --release -p blockfrac-verification -- --ignored"]
    fn growth_by_toughness_is_mesh_objective_smoke() {
        growth_honours_k_ic(&[0.2, 0.1]);
    }

    /// Growth by toughness on 0.05 m blocks (20 across the final radius; `--ignored`,
    /// tens of minutes): the apparent toughness where R grew within 15 % of K_Ic, and
    /// the toughness vertex's rows, printed (`blockfrac verify --full` has them too).
    #[test]
    #[ignore]
    fn growth_by_toughness_on_fine_blocks() {
        let runs = cases::growth_runs(&[0.05], false).unwrap();
        let rows = cases::growth_rows(&runs);
        let vertex = cases::rows(&runs).unwrap();
        for r in rows.iter().chain(&vertex) {
            println!("{r}");
        }
        assert!(rows.iter().all(|r| r.pass()));
    }

    /// Growth by toughness gives the same run with 1 and 2 threads, to the bit (the
    /// 0.2 m case over its first 8 steps: the fracture grows from its notch).
    #[test]
    fn growth_by_toughness_is_deterministic_across_threads() {
        let case = PropagationCase {
            steps: 8,
            ..PropagationCase::radial_toughness_growth(0.2)
        };
        let bits = |threads| {
            blockfrac_sim::testing::with_threads(threads, || case.run().unwrap())
                .samples
                .iter()
                .map(|s| [s.length, s.opening, s.pressure].map(f64::to_bits))
                .collect::<Vec<_>>()
        };
        let one = bits(1);
        assert!(
            one.windows(2).any(|w| w[1][0] != w[0][0]),
            "the fracture grew"
        );
        assert_eq!(one, bits(2));
    }

    /// The radial viscosity-vertex fracture at two smoke sizes (edge 50 and 30 mm on the
    /// plane, 8 and 13 edges across the final radius), both in the viscosity vertex
    /// (`t / t_mk` < 0.045 with the apparent toughness): both complete with the volume
    /// balance to 1e-6, the error of R over the last 80 % of the time falls from the
    /// coarse to the fine mesh, and on the fine one w(0) within the acceptance (15 %)
    /// and R within 13 % (measured: R 16.8 and 11.5 %, w(0) 17.5 and 14.3 %). R's
    /// tolerance is this model's accuracy at this size, not the acceptance (10 %), which
    /// the finer meshes of `blockfrac verify --full` meet
    /// (`verification/propagation/README.md`).
    #[test]
    #[ignore = "about 3 minutes: cargo test --release -p blockfrac-verification -- --ignored"]
    fn radial_viscosity_vertex_converges() {
        let [coarse, fine] = smoke(PropagationCase::radial_viscosity, [0.05, 0.03], |c| {
            t_mk_regime(c, false)
        });
        assert!(fine.length < coarse.length);
        assert!(fine.length <= 0.13 && fine.opening <= 0.15);
    }

    /// The radial toughness-vertex fracture at two smoke sizes (edge 30 and 20 mm on the
    /// plane, 2 and 3 edges across the cohesive zone's characteristic length): both in
    /// the toughness vertex (`t / t_mk` > 2.6e6), the volume balance to 1e-6, the error
    /// of R over the last 80 % of the time falls from the coarse to the fine mesh, and on
    /// the fine one R and w(0) are within the acceptance (10 and 15 %; measured 7.2 and
    /// 4.5 %, 13.1 and 13.3 %). The net pressure is not (acceptance 20 %): it is checked
    /// within 50 % (measured 50.3 and 43.1 %), this model's accuracy at the start of the
    /// compared time, where the fracture is small: about 10 edges across R (the blocks
    /// too stiff, `penny_ratios`) and `l_ch / R` = 0.29; the error falls to about 18 % at
    /// 10 s (`verification/propagation/README.md`).
    #[test]
    #[ignore = "about 2 minutes: cargo test --release -p blockfrac-verification -- --ignored"]
    fn radial_toughness_vertex_converges() {
        let [coarse, fine] = smoke(PropagationCase::radial_toughness, [0.03, 0.02], |c| {
            t_mk_regime(c, true)
        });
        assert!(fine.length < coarse.length);
        assert!(fine.length <= 0.10 && fine.opening <= 0.15);
        assert!(fine.net_pressure <= 0.50);
    }

    /// The KGD fracture in the viscosity regime at the smoke size (edge 50 mm on the
    /// plane, 8 edges across the final half-length), with `K_m` below 1 (the joints'
    /// apparent toughness): it completes with the volume balance to 1e-6, and its
    /// half-length and w(0) are within 32 and 18 % over the last 80 % of the time
    /// (measured: 28.5 and 16.6 %): this model's accuracy at this size (the same long,
    /// thin fracture as the radial viscosity vertex), not the acceptance (10 % on the
    /// half-length).
    #[test]
    #[ignore = "about 3 minutes: cargo test --release -p blockfrac-verification -- --ignored"]
    fn kgd_viscosity_vertex_smoke() {
        let [e] = smoke(PropagationCase::kgd_viscosity, [0.05], |c| {
            let km = c.kgd_toughness_number().unwrap();
            (format!("K_m = {km:.3}"), km < 1.0)
        });
        assert!(e.length <= 0.32 && e.opening <= 0.18);
    }
}

mod cohesive_tests {
    use super::super::*;
    use blockfrac_sim::joint::{is_cracked, normal_opening};

    /// The mechanics' softening ("Softening" in `mech::fracture`): a pre-broken quarter
    /// penny of 0.3 m under 1.2 MPa (no in-situ stress) on the toughness case's 50 mm
    /// mesh, its rim joints softening. After the break-and-resolve loop, the solved
    /// displacements are in equilibrium with the tractions the cohesive joints' law gives
    /// at them: the force residual `b - K u` with the law's tractions as loads, at every
    /// block node of a cohesive joint (intact, past its peak, opening), is within 2 % of
    /// `T` times the node's share of cohesive area (the loop stops when no traction moves
    /// by 1 % of T), and there is a cohesive zone to check.
    #[test]
    fn cohesive_joints_carry_their_law() {
        let case = PropagationCase::radial_toughness(0.05);
        let (model, _, _, mut mech) = case.pressurised_penny(0.3, 1.2e6).unwrap();
        mech.set_joint_params(&model, case.joint_params(&model))
            .unwrap();
        mech.solve_with_failure(&model, &FailureSettings::default())
            .unwrap();
        // The settled loop's loads carry each cohesive joint's law at the solved `u`.
        let b = mech.load(&model);
        let mut ku = vec![0.0; b.len()];
        mech.operator().apply(&mech.u, &mut ku);
        let t = case.plane_tensile_strength;
        let mut share = vec![0.0; b.len() / 3];
        let mut n = 0usize;
        for (j, jt) in model.joints.iter().enumerate() {
            let (prm, state) = (&mech.joint_params()[j], &mech.joint_states()[j]);
            let insitu = mech.joint_insitu(&model, j);
            let kin = mech.joint_kinematics(&model, j);
            if state.is_broken()
                || !is_cracked(prm, state)
                || normal_opening(prm, &insitu, &kin) <= 0.0
            {
                continue;
            }
            n += 1;
            for c in &jt.contacts {
                for node in c.nodes {
                    share[node.idx()] += jt.area / 3.0;
                }
            }
        }
        let mut worst = 0.0f64;
        for (node, &a) in share.iter().enumerate().filter(|(_, a)| **a > 0.0) {
            let r: f64 = (0..3)
                .map(|k| (b[3 * node + k] - ku[3 * node + k]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = worst.max(r / (t * a));
        }
        println!(
            "{n} cohesive joints; worst residual {:.3} % of T on their nodes",
            100.0 * worst
        );
        assert!(n >= 10);
        assert!(worst <= 0.02);
    }
}

mod elastic_tests {
    use super::super::*;

    /// The elastic error of the propagation meshes: a pre-broken quarter penny of 0.4 m
    /// (the final radius) under 1 MPa, against Sneddon. The opening at the source and
    /// the volume are low (the blocks are too stiff) and come closer to Sneddon from the
    /// coarse to the fine mesh; the propagation's w(0) error has the same size. Measured:
    /// opening 79.3, 86.6, 88.2, 89.4, 90.0 % and volume 66.1, 77.9, 81.6, 84.0, 86.0 % of
    /// Sneddon's at edges of 50, 30, 20, 15 and 10 mm (a uniform edge converges slowly:
    /// the crack tip's square root is what the constant-strain blocks miss).
    #[test]
    fn propagation_mesh_penny_against_sneddon() {
        let mut last = (0.0, 0.0);
        for edge in [0.05, 0.03] {
            let (w, v) = PropagationCase::radial_viscosity(edge)
                .penny_ratios(0.4)
                .unwrap();
            println!(
                "quarter penny R = 0.4 m, edge {edge} m: opening at the source {:.1} %, volume {:.1} % of Sneddon's",
                100.0 * w,
                100.0 * v
            );
            assert!(w < 1.0 && v < 1.0 && w > last.0 && v > last.1);
            last = (w, v);
        }
    }
}

mod partly_open_tests {
    use super::super::*;
    use blockfrac_sim::joint::{normal_opening, JointState};
    use blockfrac_sim::mech::operator::{contact_is_open, is_partly_open};

    /// Contact at every sub-contact of the broken joints (`mech::fracture`, "Partly open
    /// joints"): on the viscosity case's 50 mm mesh, the plane's joints within 0.3 m of
    /// the source pre-broken, under its in-situ closure (10 MPa, pore pressure 9.9 MPa),
    /// each sub-contact loaded by its knot's pressure `sigma_0 + 1 MPa (1 - r / 0.25 m)`
    /// (above the closure inside 0.25 m, below it outside). Solved with the failure
    /// loop, the contact conditions are checked at each sub-contact of every broken
    /// joint, on the sub-contact's own displacement: an open one has its faces apart, a
    /// closed one is in compression, to 10 kPa of the spring's traction (`kn` times the
    /// normal opening from the zero-effective-stress state; 1 % of the 1 MPa net
    /// pressure). With sub-contacts that open and close on their own (`partly_open`)
    /// none is against its state and some joints are partly open (measured: 26, and
    /// none against its state); with joints that open and close as a whole (the
    /// default) some are (measured: 30 sub-contacts, the worst at 0.37 MPa of tension in
    /// a closed joint's spring), which is what the setting is for.
    #[test]
    fn sub_contacts_open_and_close_on_their_own() {
        let case = PropagationCase::radial_viscosity(0.05);
        let (model, source) = case.model().unwrap();
        let pre: Vec<bool> = model
            .joints
            .iter()
            .map(|j| j.on_plane && case.distance(source, j.centroid) < 0.3)
            .collect();
        let pressure = |k: blockfrac_sim::ids::KnotId| {
            let r = case.distance(source, model.knots[k.idx()]);
            case.confining + 1e6 * (1.0 - r / 0.25)
        };
        let violations = |partly_open: bool| {
            let mut mech = Mechanics::new(&model, &case.mech_input(), &pre).unwrap();
            mech.set_joint_params(&model, case.joint_params(&model))
                .unwrap();
            for (j, jt) in model.joints.iter().enumerate().filter(|(j, _)| pre[*j]) {
                let pc = jt.contacts.map(|c| pressure(c.knot));
                mech.set_contact_pressures(j, (pc[0] + pc[1] + pc[2]) / 3.0, pc);
            }
            let settings = FailureSettings {
                contact: if partly_open {
                    ContactModel::PartlyOpen
                } else {
                    ContactModel::WholeJoint
                },
                ..FailureSettings::coupled()
            };
            mech.solve_with_failure(&model, &settings).unwrap();
            let (mut bad, mut partly, mut worst) = (0usize, 0usize, 0.0f64);
            for (j, state) in mech.joint_states().iter().enumerate() {
                if !state.is_broken() {
                    continue;
                }
                let open = match state {
                    JointState::Open(_) => 7,
                    _ => mech.open_contacts(j),
                };
                if is_partly_open(open) {
                    partly += 1;
                }
                let (prm, insitu) = (&mech.joint_params()[j], mech.joint_insitu(&model, j));
                for c in 0..3 {
                    let u = normal_opening(prm, &insitu, &mech.contact_kinematics(&model, j, c));
                    // How far the sub-contact is on the wrong side of its contact state.
                    let wrong = prm.kn * if contact_is_open(open, c) { -u } else { u };
                    worst = worst.max(wrong);
                    if wrong > 1e4 {
                        bad += 1;
                    }
                }
            }
            println!(
                "partly_open {partly_open}: {partly} joints partly open, {bad} sub-contacts against their state (worst {:.3} MPa)",
                worst / 1e6
            );
            (bad, partly)
        };
        let (bad, partly) = violations(true);
        let (bad_whole, partly_whole) = violations(false);
        assert_eq!(bad, 0);
        assert!(partly >= 5);
        assert!(bad_whole > 0);
        assert_eq!(partly_whole, 0);
    }
}

mod resume_tests {
    use super::super::*;
    use blockfrac_sim::checkpoint::{Reader, Writer};
    use blockfrac_sim::mech::operator::is_partly_open;

    /// Bit patterns of what a step leaves: the well pressure, the displacements, the
    /// joint states, each joint's open sub-contacts and the whole checkpoint.
    type Fingerprint = (u64, Vec<u64>, Vec<i32>, Vec<u8>, Vec<u8>);

    fn fingerprint(c: &Coupled, joints: usize) -> Fingerprint {
        let mut w = Writer::new();
        c.checkpoint(&mut w);
        (
            c.flow.well_pressure().to_bits(),
            c.mech.u.iter().map(|x| x.to_bits()).collect(),
            c.mech.joint_states().iter().map(|s| s.code()).collect(),
            (0..joints).map(|j| c.mech.open_contacts(j)).collect(),
            w.into_bytes(),
        )
    }

    /// A propagation run with partly open joints (the radial viscosity case, 50 mm),
    /// checkpointed while joints on the front are partly open, continues bit for bit
    /// after a resume as the uninterrupted run does: the sub-contacts' states, the
    /// coarse level's partial ties (computed again from them on resume) and the flow's
    /// per-knot apertures are all carried.
    #[test]
    fn a_resumed_partly_open_run_repeats_the_uninterrupted_one() {
        let case = PropagationCase::radial_viscosity(0.05);
        let (model, source) = case.model().unwrap();
        let (q, _) = case.schedule().unwrap();
        let rate = WellControl::Rate(case.model_rate(q));
        let joints = model.joints.len();
        let partly = |c: &Coupled| {
            (0..joints)
                .filter(|&j| is_partly_open(c.mech.open_contacts(j)))
                .count()
        };
        let mut c = case.coupled(&model, source).unwrap();
        let mut checkpoint = None;
        for _ in 0..40 {
            c.step(0.1, rate).unwrap();
            if partly(&c) >= 2 {
                checkpoint = Some(fingerprint(&c, joints).4);
                break;
            }
        }
        let checkpoint = checkpoint.expect("no partly open joint in 4 s");
        let mut continued = Vec::new();
        let mut partly_seen = 0;
        for _ in 0..3 {
            c.step(0.1, rate).unwrap();
            partly_seen = partly_seen.max(partly(&c));
            continued.push(fingerprint(&c, joints));
        }
        eprintln!("{partly_seen} partly open joints at most after the checkpoint");
        assert!(
            partly_seen >= 2,
            "the test would not test partly open joints"
        );

        let mut resumed = case.coupled(&model, source).unwrap();
        let mut r = Reader::new(&checkpoint);
        resumed.resume(&mut r).unwrap();
        r.finish().unwrap();
        for (k, want) in continued.iter().enumerate() {
            resumed.step(0.1, rate).unwrap();
            let got = fingerprint(&resumed, joints);
            assert_eq!(got.0, want.0, "well pressure after step {k}");
            assert!(got.1 == want.1, "displacements after step {k}");
            assert!(got.2 == want.2, "joint states after step {k}");
            assert!(got.3 == want.3, "open sub-contacts after step {k}");
            assert!(got.4 == want.4, "checkpoint after step {k}");
        }
    }
}
