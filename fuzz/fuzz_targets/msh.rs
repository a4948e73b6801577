//! The Gmsh MSH 4.1 importer (`blockfrac_mesh::msh::parse_msh_detailed`): any bytes give a
//! valid mesh or an error, never a panic. A mesh it accepts is checked against the
//! invariants the importer promises and must survive an export/import round trip.
#![no_main]

use blockfrac_mesh::msh::{parse_msh, parse_msh_detailed, to_msh_string};
use blockfrac_mesh::quality::tet_volume;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(import) = parse_msh_detailed(data, "fuzz") else {
        return;
    };
    let m = import.mesh;
    let n = m.points.len();
    for (t, v) in m.tets.iter().enumerate() {
        assert!(v.iter().all(|&i| (i as usize) < n), "tet {t} out of range");
        let vol = tet_volume(&m.tet_points(t));
        assert!(vol > 0.0, "tet {t} not positively oriented: {vol}");
    }
    for f in &m.boundary {
        assert!(f.vertices.iter().all(|v| (v.0 as usize) < n));
    }
    let text = to_msh_string(&m).expect("export of an imported mesh");
    let back = parse_msh(text.as_bytes(), "round trip").expect("re-import of the export");
    assert_eq!(back.points.len(), m.points.len());
    assert_eq!(back.tets, m.tets);
});
