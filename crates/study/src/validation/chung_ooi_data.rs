//! The curves of Chung & Ooi (2011) for tests 5–8, as two public re-implementations of the
//! benchmark digitised them from the paper's figures (points copied as data, rounded to four
//! decimals; the digitising itself is good to about ±0.02–0.05 in y, judging by where the two
//! sources digitised the same curve: Kratos' steel spin and PySPH's differ by up to 0.05).
//!
//! Sources (read at the commits the index holds):
//! - **Kratos**: KratosMultiphysics/Kratos,
//!   `applications/DEMApplication/tests/DEM3D_chung_ooi_tests/paper_data_5_to_8/`
//!   `benchmark5_graph2.dat` (test 5 spin: series "Steel", "Polyethylene", "FEM"),
//!   `benchmark6_graph1.dat` (test 6 β: "Al. alloy", "Nylon"), `benchmark8_graph2.dat` and
//!   `benchmark8_graph4.dat` (tan recoil against tan incidence, series "Two spheres impact
//!   (case A)", "(case B)", "Sphere vs rigid surface (Test 6)"). Kratos' own checks
//!   (`python_scripts/Chung_Ooi_class.py`) compare only the sliding regime ("for the time
//!   being") with a mean absolute error below 10 % of the reference.
//! - **PySPH**: dineshadepu/pysph, `pysph/examples/dem/discontinuous_dem/`
//!   `chung_test_5_normalized_recoil_angle_vs_normalized_incident_angle_{steel,polyethylene}.csv`
//!   (test 5 recoil), `chung_test_8_tng_coeff_case_{a,b}_aa.csv` (test 8 β, Al alloy),
//!   `test_chung_paper/chung_test_7_pre_c_ang_vel_vs_post_c_tng_vel_copper.csv` (test 7).
//!
//! Where they differ or are unclear (said in docs/validation.md too):
//! - Test 7: both give V'_ct = 0 at every ω₀ (Kratos writes zeros; PySPH's copper points scatter
//!   within ±0.1 m/s of 0, the digitising of a flat line): the counter-rotating pair has no
//!   slip, so the reference is the closed form.
//! - Test 8: the two sources disagree on what the paper's cases A and B are (PySPH: R₂ = 5 R₁,
//!   ρ₂ = 1000 ρ₁, and case A with a 1000× shear modulus; Kratos' files label the same columns
//!   "case A/B" in the data and "Al. alloy/Nylon" in its plot script). Their case A curves equal
//!   test 6's (Al alloy) to the digitising; case B departs only in the sticking range. polydem's
//!   test 8 is compared with case A (and with its own test 6: for one material the normalised
//!   impact of any two spheres is the sphere-on-plane one, see [`super::chung_ooi`]).
//! - The test 6 tan-recoil series of `benchmark8_graph2.dat` and `benchmark8_graph4.dat` differ
//!   by up to 0.07 between tan θ = 1.2 and 1.7 (two digitisings, materials unnamed): drawn, not
//!   tested; β covers the same impacts.

/// One digitised curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Digitised {
    /// Legend text.
    pub label: &'static str,
    /// Where the points come from (repository and file).
    pub source: &'static str,
    /// (x, y) points as digitised.
    pub points: &'static [(f64, f64)],
}

/// Test 5, V'_st/(μ V'_cn) against Ψ, steel.
pub const T5_RECOIL_STEEL: Digitised = Digitised {
    label: "paper, steel",
    source: "dineshadepu/pysph chung_test_5_normalized_recoil_angle_vs_normalized_incident_angle_steel.csv",
    points: &[
        (0.0493, -0.1088),
        (0.2386, -0.2971),
        (0.6736, -0.5481),
        (0.9763, -0.7364),
        (1.3357, -1.0084),
        (1.6764, -1.3013),
        (2.0358, -1.5523),
        (2.3387, -1.8661),
        (3.0011, -2.4519),
        (3.3415, -2.6402),
        (4.0030, -2.7448),
        (5.0029, -1.9916),
        (6.0024, -1.0293),
        (10.0003, 2.9456),
        (12.3006, 5.4351),
    ],
};

/// Test 5, V'_st/(μ V'_cn) against Ψ, polyethylene.
pub const T5_RECOIL_PE: Digitised = Digitised {
    label: "paper, polyethylene",
    source: "dineshadepu/pysph chung_test_5_normalized_recoil_angle_vs_normalized_incident_angle_polyethylene.csv",
    points: &[
        (0.0492, -0.0460),
        (0.3331, -0.3389),
        (0.6736, -0.5272),
        (1.0144, -0.9038),
        (1.3359, -1.1130),
        (1.6767, -1.4895),
        (1.9796, -1.7824),
        (2.3391, -2.0962),
        (2.9638, -2.7238),
        (3.3421, -2.9540),
        (4.0222, -2.8912),
        (5.0408, -2.0335),
        (5.9647, -1.0502),
        (10.0003, 2.9665),
        (12.3197, 5.3305),
    ],
};

/// Test 5, R ω'/(μ V_cn) against Ψ, steel.
pub const T5_SPIN_STEEL: Digitised = Digitised {
    label: "paper, steel",
    source: "KratosMultiphysics/Kratos benchmark5_graph2.dat, series Steel",
    points: &[
        (0.0578, -0.1055),
        (0.3526, -0.4301),
        (0.6821, -0.8197),
        (0.9942, -1.2498),
        (1.3410, -1.6637),
        (1.6879, -2.0938),
        (2.0000, -2.5240),
        (2.3295, -2.9784),
        (2.9884, -3.9037),
        (3.3179, -4.2932),
        (3.9942, -4.8368),
        (5.0000, -5.0068),
        (6.0058, -5.0062),
        (10.0116, -5.0041),
        (20.0000, -4.9905),
    ],
};

/// Test 5, R ω'/(μ V_cn) against Ψ, polyethylene.
pub const T5_SPIN_PE: Digitised = Digitised {
    label: "paper, polyethylene",
    source: "KratosMultiphysics/Kratos benchmark5_graph2.dat, series Polyethylene",
    points: &[
        (0.0751, -0.0974),
        (0.3526, -0.4382),
        (0.6821, -0.9009),
        (0.9942, -1.3310),
        (1.3410, -1.7611),
        (1.6879, -2.2156),
        (2.0173, -2.6701),
        (2.3468, -3.1165),
        (3.0231, -4.0498),
        (3.3353, -4.4556),
        (4.0116, -4.9342),
        (5.0000, -4.9662),
        (6.0058, -4.9575),
        (9.9942, -4.9635),
        (20.0000, -4.9418),
    ],
};

/// Test 5, R ω'/(μ V_cn) against Ψ, the paper's finite-element points.
pub const T5_SPIN_FEM: Digitised = Digitised {
    label: "paper, FEM",
    source: "KratosMultiphysics/Kratos benchmark5_graph2.dat, series FEM",
    points: &[
        (0.0058, 0.0000),
        (0.3179, -0.1866),
        (0.5954, -0.4056),
        (0.8902, -0.6653),
        (1.1850, -0.9818),
        (1.5318, -1.3551),
        (1.8960, -1.7933),
        (2.2775, -2.3208),
        (2.7630, -2.8564),
        (3.3006, -3.4407),
        (3.8902, -4.0412),
        (4.6879, -4.5685),
        (5.6590, -4.9415),
        (7.0289, -4.9407),
        (9.0405, -4.9721),
        (12.3353, -4.9703),
        (18.8035, -4.9749),
    ],
};

/// Test 6, β against χ = 7/2 μ (1+e)/tan θ, Al alloy.
pub const T6_BETA_AL: Digitised = Digitised {
    label: "paper, Al alloy",
    source: "KratosMultiphysics/Kratos benchmark6_graph1.dat, series Al. alloy",
    points: &[
        (0.1762, -0.8200),
        (0.3524, -0.6335),
        (0.5507, -0.4447),
        (0.7709, -0.2428),
        (0.9692, -0.0277),
        (1.1894, 0.0974),
        (1.4537, 0.1193),
        (1.7401, 0.0996),
        (2.0925, 0.0579),
        (2.4890, 0.0052),
        (2.9956, -0.0497),
        (3.6344, -0.1001),
        (4.5154, -0.1396),
        (5.7489, -0.1748),
        (7.8194, -0.2077),
        (11.8943, -0.2582),
        (24.0088, -0.3416),
    ],
};

/// Test 6, β against χ, nylon.
pub const T6_BETA_NYLON: Digitised = Digitised {
    label: "paper, nylon",
    source: "KratosMultiphysics/Kratos benchmark6_graph1.dat, series Nylon",
    points: &[
        (0.1762, -0.8244),
        (0.3744, -0.6379),
        (0.5727, -0.4425),
        (0.7489, -0.2428),
        (0.9692, -0.0255),
        (1.1894, 0.0930),
        (1.4537, 0.1193),
        (1.7401, 0.1171),
        (2.0925, 0.0952),
        (2.5110, 0.0557),
        (2.9956, 0.0074),
        (3.6123, -0.0562),
        (4.5154, -0.1199),
        (5.7709, -0.1594),
        (7.8194, -0.1177),
        (11.9163, -0.1133),
        (24.0088, -0.1155),
    ],
};

/// Test 6, tan recoil against tan incidence (first digitising).
pub const T6_RECOIL_A: Digitised = Digitised {
    label: "paper, test 6 (digitising 1)",
    source: "KratosMultiphysics/Kratos benchmark8_graph2.dat, series Sphere vs rigid surface (Test 6)",
    points: &[
        (0.0768, 0.0136),
        (0.1663, 0.0464),
        (0.2628, 0.0791),
        (0.3661, 0.1119),
        (0.4557, 0.1119),
        (0.5728, 0.1119),
        (0.6900, 0.0628),
        (0.8415, -0.0191),
        (1.0000, -0.1010),
        (1.1860, -0.2974),
        (1.4272, -0.3956),
        (1.7303, -0.4120),
        (2.1437, 0.0955),
        (2.7500, 1.3070),
        (3.7215, 3.2715),
        (5.6644, 7.1514),
        (7.1043, 10.0000),
    ],
};

/// Test 6, tan recoil against tan incidence (second digitising).
pub const T6_RECOIL_B: Digitised = Digitised {
    label: "paper, test 6 (digitising 2)",
    source: "KratosMultiphysics/Kratos benchmark8_graph4.dat, series Sphere vs a rigid surface (Test 6)",
    points: &[
        (0.0820, 0.0284),
        (0.1752, 0.0455),
        (0.2684, 0.0795),
        (0.3617, 0.1307),
        (0.4621, 0.1136),
        (0.5768, 0.0455),
        (0.6916, -0.0057),
        (0.8350, -0.0909),
        (1.0000, -0.2102),
        (1.1865, -0.2955),
        (1.4232, -0.3466),
        (1.7316, -0.3466),
        (2.1404, 0.0966),
        (2.7500, 1.2898),
        (5.6691, 7.1364),
        (7.0891, 10.0000),
    ],
};

/// Test 7, final tangential centre velocity against ω₀, copper.
pub const T7_VT_COPPER: Digitised = Digitised {
    label: "paper, copper",
    source: "dineshadepu/pysph test_chung_paper/chung_test_7_pre_c_ang_vel_vs_post_c_tng_vel_copper.csv",
    points: &[
        (-0.0331, 0.0210),
        (0.1325, 0.0210),
        (0.2649, 0.0210),
        (1.0596, -0.0210),
        (1.5894, 0.0210),
        (2.5166, -0.0210),
        (4.2384, 0.0210),
        (5.4305, -0.0629),
        (7.4834, -0.1048),
        (11.1921, -0.1048),
        (22.8477, 0.0210),
    ],
};

/// Test 8, β against χ, Al alloy, case A.
pub const T8_BETA_A: Digitised = Digitised {
    label: "paper, case A (Al alloy)",
    source: "dineshadepu/pysph chung_test_8_tng_coeff_case_a_aa.csv",
    points: &[
        (0.2183, -0.8211),
        (0.3654, -0.6316),
        (0.5483, -0.4351),
        (0.7314, -0.2351),
        (0.9862, -0.0175),
        (1.2027, 0.0807),
        (1.2033, 0.1088),
        (1.5249, 0.1158),
        (1.8457, 0.0877),
        (2.0952, 0.0667),
        (2.4510, 0.0035),
        (3.1282, -0.0561),
        (3.6273, -0.0947),
        (4.5550, -0.1368),
        (5.7328, -0.1719),
        (7.9105, -0.2105),
        (11.9453, -0.2526),
        (24.0151, -0.3228),
    ],
};

/// Test 8, β against χ, Al alloy, case B.
pub const T8_BETA_B: Digitised = Digitised {
    label: "paper, case B (Al alloy)",
    source: "dineshadepu/pysph chung_test_8_tng_coeff_case_b_aa.csv",
    points: &[
        (0.2183, -0.8211),
        (0.3654, -0.6316),
        (0.5483, -0.4351),
        (0.7314, -0.2351),
        (0.9862, -0.0175),
        (1.2027, 0.0807),
        (1.2033, 0.1088),
        (1.5249, 0.1158),
        (1.8457, 0.0877),
        (2.0952, 0.0667),
        (2.4510, 0.0035),
        (3.1282, -0.0561),
        (3.6627, -0.1123),
        (4.4832, -0.1544),
        (5.7330, -0.1614),
        (7.8412, -0.1123),
        (11.8770, -0.1123),
        (24.0558, -0.1018),
    ],
};

/// Test 8, tan recoil against tan incidence, case B (case A is [`T6_RECOIL_A`]'s points).
pub const T8_RECOIL_B: Digitised = Digitised {
    label: "paper, case B",
    source: "KratosMultiphysics/Kratos benchmark8_graph2.dat, series Two spheres impact (case B)",
    points: &[
        (0.0768, 0.0136),
        (0.1663, 0.0464),
        (0.2628, 0.0791),
        (0.3661, 0.1119),
        (0.4557, 0.1119),
        (0.5728, 0.1119),
        (0.6900, 0.0628),
        (0.8415, -0.0191),
        (1.0000, -0.1010),
        (1.1860, -0.1828),
        (1.4272, -0.2483),
        (1.7303, -0.2810),
        (2.1437, 0.0955),
        (2.7500, 1.3070),
        (3.7215, 3.2715),
        (5.6644, 7.1514),
        (7.1043, 10.0000),
    ],
};
