//! The soft-contact warning under the bed's weight (translate/softness.rs), on our own
//! fixture deck `settle_box.mfx` (z from 0 to 0.04 m along gravity 9.81 m/s², phase 1
//! uniform on [1.8, 2.2] mm at 2500 kg/m³, phase 2 of 1.5 mm at 1000 kg/m³):
//! p = 0.64 · 2500 · 9.81 · 0.04 = 627.84 Pa, F = p · (2.2 mm)² = 3.0387e-3 N, carried by a
//! 1.5 mm particle. LSD: δ = F/kn (kn_w for a wall) over 1.5 mm; Hertz: δ = (3F/(4E*√R*))^(2/3)
//! with E* = 1/(2(1−ν²)/E) for E = 1e5 Pa, ν = 0.3 (phases and wall alike), R* = 0.75·1.1/1.85 mm
//! for the pair and 0.75 mm for the wall. The warning comes when that exceeds the guard's
//! overlap limit in effect.

mod common;

use common::deck;

fn fixture() -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/settle_box.mfx"),
    )
    .unwrap()
}

fn bed_warning(notes: &[String]) -> Option<&String> {
    notes
        .iter()
        .find(|n| n.contains("are soft for the deck's size range"))
}

#[test]
fn stiff_enough_decks_get_no_bed_weight_warning() {
    // kn = 1000 N/m: δ = 3.0387e-3 / 1000 = 3.0e-6 m = 0.002 of 1.5 mm, under 0.2.
    let t = deck(&fixture()).unwrap();
    assert_eq!(bed_warning(&t.notes), None, "{:?}", t.notes);
}

#[test]
fn a_soft_lsd_deck_is_warned_with_the_overlap_under_the_beds_weight() {
    // kn = 5, kn_w = 40 N/m: pair 3.0387e-3 / 5 / 1.5e-3 = 0.4052, wall 0.0506. The impact
    // estimate (a 2 mm, 2500 kg/m³ D_P0 particle falling 0.04 m at 0.886 m/s onto kn_w = 40,
    // e = 0.6: v·√(m/kn_w)·f/d = 0.2266 × 0.795 = 0.180) leaves the default limit 0.2.
    let text = fixture().replace("kn = 1.0d3   kn_w = 2.0D3", "kn = 5.0   kn_w = 40.0");
    let t = deck(&text).unwrap();
    let w = bed_warning(&t.notes).unwrap_or_else(|| panic!("{:?}", t.notes));
    for needle in [
        "warning: the contacts (kn, kn_w)",
        "1.5000–2.2000 mm",
        "0.040 m",
        "p = 6.2784e2 Pa",
        "F = p·d_max² = 3.0387e-3 N",
        "F/kn = 0.405 of its diameter and a wall by 0.051",
        "above the stability guard's overlap limit 0.2 ",
        "[run] max_overlap (dem-run --max-overlap)",
    ] {
        assert!(w.contains(needle), "`{needle}` not in: {w}");
    }
}

#[test]
fn a_soft_hertz_deck_is_warned_with_hertz_overlaps() {
    // E = 1e4 Pa, ν = 0.3: E* = 5.4945e3 Pa; pair δ/d_min = 0.4853, wall 0.4081 (Hertz decks
    // keep the default limit 0.2).
    let text = fixture()
        .replace("des_coll_model = 'LSD'", "des_coll_model = 'HERTZIAN'")
        .replace(
            "kn = 1.0d3   kn_w = 2.0D3",
            "e_young(1) = 2*1.0e4  v_poisson(1) = 2*0.3  ew_young = 1.0e4  vw_poisson = 0.3",
        );
    let t = deck(&text).unwrap();
    let w = bed_warning(&t.notes).unwrap_or_else(|| panic!("{:?}", t.notes));
    for needle in [
        "(e_young, v_poisson, ew_young, vw_poisson)",
        "(3F/(4E*√R*))^(2/3) = 0.485 of its diameter and a wall by 0.408",
        "limit 0.2",
    ] {
        assert!(w.contains(needle), "`{needle}` not in: {w}");
    }
    // Stiffer by 10⁵ in E: overlaps fall by (10⁵)^(2/3) = 2154×, no warning.
    let stiff = text
        .replace("e_young(1) = 2*1.0e4", "e_young(1) = 2*1.0e9")
        .replace("ew_young = 1.0e4", "ew_young = 1.0e9");
    assert_eq!(bed_warning(&deck(&stiff).unwrap().notes), None);
}
