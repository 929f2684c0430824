//! The externally produced contact table of DTU's dytsi (S1002 on UIC60 1:40,
//! r0 = 0.425 m; `sim/data/contact/dytsi_rsgeo_s1002_uic60_1in40.csv`, source in
//! its header) imported, validated, and its centre values printed next to the
//! project's S1002 (UIC 510-2 / EN 13715) at the table's contact position
//! taken 0.75 m from the track centre (printed for comparison only: the
//! table's wheel-frame origin is not established, and the two differ by
//! 39 µm in radius and 3 mrad in contact angle).

use std::path::Path;

use sim::contact::table_import::{ContactTable, PositionFrame};
use track_data::profile::Profile;

fn rsgeo() -> ContactTable {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/contact/dytsi_rsgeo_s1002_uic60_1in40.csv");
    ContactTable::load(&p).unwrap()
}

#[test]
fn dytsi_table_imports_with_its_centre_values() {
    let t = rsgeo();
    assert_eq!(t.position_frame, PositionFrame::Track);
    assert_eq!(t.y.len(), 341);
    assert!(t.wheels[0].hertz.is_some());
    t.check_covers(0.017).unwrap();
    assert!(t.check_covers(0.018).is_err());
    // Mirrored from one wheel: symmetric by construction, and measured so.
    let a = t.asymmetry().expect("the grid is symmetric");
    assert!(a.radius_m < 1e-12 && a.angle_rad < 1e-12, "{a:?}");
    let c = t.centre().unwrap();
    println!(
        "dytsi RSGEO S1002/UIC60 1:40 at y = 0: conicity {:.4}, contact angle {:.5} rad, \
         contact-angle slope {:.3} rad/m, r {:.7} m",
        c.conicity, c.angle_rad[0], c.angle_slope_per_m, c.radius_m[0]
    );
    // Independent: the S1002 profile at the table's contact position.
    let ycp_w = t.wheels[0].position[t.y.len() / 2] - 0.75;
    let s1002 = Profile::s1002().evaluate(ycp_w);
    let r_indep = 0.425 - s1002.z;
    let angle_indep = s1002.slope.atan();
    println!(
        "S1002 at the contact position {:.2} mm: r {:.7} m, slope angle {:.5} rad",
        ycp_w * 1e3,
        r_indep,
        angle_indep
    );
    // Δr grows with y: a positive conicity, below the 0.4 of worn profiles.
    assert!(c.conicity > 0.0 && c.conicity < 0.4, "{c:?}");
}
