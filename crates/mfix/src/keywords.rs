//! Every keyword the reader knows: those the translation uses, those that cannot change a
//! pure-DEM result (with the reason, one table), and those refused by name.
//!
//! A keyword in none of the lists is an error naming it, its line and the nearest known key.

/// Keywords the translation reads (their values decide the scene, or a refusal).
pub const USED: &[&str] = &[
    // Run control.
    "run_name",
    "description",
    "units",
    "run_type",
    "time",
    "tstop",
    "dtsolid_factor",
    "gravity",
    "gravity_x",
    "gravity_y",
    "gravity_z",
    "des_intg_method",
    // Domain and geometry.
    "coordinates",
    "x_min",
    "x_max",
    "y_min",
    "y_max",
    "z_min",
    "z_max",
    "xlength",
    "ylength",
    "zlength",
    "no_k",
    "cartesian_grid",
    "use_stl",
    "cyclic_x",
    "cyclic_y",
    "cyclic_z",
    "cyclic_x_pd",
    "cyclic_y_pd",
    "cyclic_z_pd",
    // The gas: only to decide whether it can move particles.
    "ro_g0",
    "momentum_x_eq",
    "momentum_y_eq",
    "momentum_z_eq",
    "energy_eq",
    "species_eq",
    "nmax_g",
    "nmax_s",
    "des_oneway_coupled",
    "des_continuum_coupled",
    // Solids.
    "mmax",
    "solids_model",
    "d_p0",
    "ro_s0",
    "particles",
    "gener_part_config",
    // Contact.
    "des_coll_model",
    "kn",
    "kn_w",
    "kt_fac",
    "kt_w_fac",
    "des_en_input",
    "des_en_wall_input",
    "des_et_input",
    "des_et_wall_input",
    "des_etat_fac",
    "des_etat_w_fac",
    "mew",
    "mew_w",
    "mew_r",
    "mew_rw",
    "e_young",
    "v_poisson",
    "ew_young",
    "vw_poisson",
    "use_cohesion",
    // Initial conditions.
    "ic_x_w",
    "ic_x_e",
    "ic_y_s",
    "ic_y_n",
    "ic_z_b",
    "ic_z_t",
    "ic_ep_g",
    "ic_ep_s",
    "ic_u_s",
    "ic_v_s",
    "ic_w_s",
    "ic_theta_m",
    "ic_psd_type",
    "ic_psd_mean_dp",
    "ic_psd_stdev",
    "ic_psd_min_dp",
    "ic_psd_max_dp",
    "ic_des_lattice",
    "ic_des_spacing",
    "ic_des_space_factor_x",
    "ic_des_space_factor_y",
    "ic_des_space_factor_z",
    "ic_des_rand",
    "ic_des_rand_factor_x",
    "ic_des_rand_factor_y",
    "ic_des_rand_factor_z",
    "ic_des_np",
    "ic_des_sm",
    "ic_type",
    // Boundary conditions.
    "bc_type",
    "bc_x_w",
    "bc_x_e",
    "bc_y_s",
    "bc_y_n",
    "bc_z_b",
    "bc_z_t",
    "bc_ep_g",
    "bc_ep_s",
    "bc_u_s",
    "bc_v_s",
    "bc_w_s",
    "bc_massflow_s",
    "bc_volflow_s",
    "bc_psd_type",
    "bc_psd_mean_dp",
    "bc_psd_stdev",
    "bc_psd_min_dp",
    "bc_psd_max_dp",
    "bc_mi_start_time",
    "bc_mi_end_time",
    "bc_po_apply_to_des",
    // Particle monitors (types 101–110).
    "monitor_type",
    "monitor_name",
    "monitor_dt",
    "monitor_x_w",
    "monitor_x_e",
    "monitor_y_s",
    "monitor_y_n",
    "monitor_z_b",
    "monitor_z_t",
    "monitor_part_phase",
    "monitor_radius",
    "monitor_pmass",
    "monitor_pcount",
    "monitor_pvol",
    "monitor_ro_p",
    "monitor_vel_x",
    "monitor_vel_y",
    "monitor_vel_z",
    "monitor_pos_x",
    "monitor_pos_y",
    "monitor_pos_z",
    "monitor_rot_x",
    "monitor_rot_y",
    "monitor_rot_z",
    "bc_mi_apply_to_des",
    // Output.
    "write_vtk_files",
    "vtk_dt",
    "vtk_data",
    // STL placement (refused unless at their defaults).
    "scale_stl",
    "tx_stl",
    "ty_stl",
    "tz_stl",
    "call_usr",
];

/// Why a group of keywords cannot change a pure-DEM result.
pub struct Irrelevant {
    /// The reason, one line.
    pub reason: &'static str,
    /// The keywords.
    pub keys: &'static [&'static str],
}

/// The keywords that cannot change a pure-DEM result, grouped by reason. They are read
/// and reported once; their values are never used.
pub const IRRELEVANT: &[Irrelevant] = &[
    Irrelevant {
        reason: "gas-phase properties, time step and drag: the gas is skipped (ro_g0 = 0 or no gas momentum equations), so nothing it does reaches the particles",
        keys: &[
            "mu_g0",
            "mw_avg",
            "mw_g",
            "k_g0",
            "c_pg0",
            "dif_g0",
            "dt",
            "dt_max",
            "dt_min",
            "dt_fac",
            "detect_stall",
            "drag_type",
            "drag_c1",
            "drag_d1",
            "turbulence_model",
            "mu_gmax",
            "des_interp_scheme",
            "des_interp_on",
            "des_interp_mean_fields",
            "des_interp_width",
            "des_diffuse_width",
            "des_explicitly_coupled",
            "ic_p_g",
            "ic_t_g",
            "ic_u_g",
            "ic_v_g",
            "ic_w_g",
            "ic_x_g",
            "bc_p_g",
            "bc_t_g",
            "bc_u_g",
            "bc_v_g",
            "bc_w_g",
            "bc_x_g",
            "bc_uw_g",
            "bc_vw_g",
            "bc_ww_g",
            "bc_massflow_g",
            "bc_volflow_g",
            "bc_hw_g",
            "bc_tw_g",
        ],
    },
    Irrelevant {
        reason: "fluid grid and cut-cell construction: polydem's walls are the STL facets themselves and its neighbour search needs no fluid grid",
        keys: &[
            "imax",
            "jmax",
            "kmax",
            "dx",
            "dy",
            "dz",
            "tol_small_cell",
            "tol_small_area",
            "tol_snap",
            "tol_merge",
            "tol_stl",
            "tol_stl_dp",
            "tol_delh",
            "fac_dim_max_cut_cell",
            "dim_facets_per_cell",
            "stl_small_angle",
            "itermax_int",
            "out_stl_value",
            "stl_bc_id",
            "n_quadric",
            "ray_dir",
            "cad_propagate_order",
            "set_corner_cells",
            "print_progress_bar",
            "write_dashboard",
            "f_dashboard",
        ],
    },
    Irrelevant {
        reason: "energy and species of the solids: energy_eq and species_eq are off, so temperatures, heat capacities and conductivities never enter the motion",
        keys: &[
            "ic_t_s",
            "ic_x_s",
            "bc_t_s",
            "bc_x_s",
            "k_s0",
            "c_ps0",
            "des_em",
            "species_g",
            "species_s",
            "species_alias_g",
            "species_alias_s",
        ],
    },
    Irrelevant {
        reason: "two-fluid-model (TFM) closures: the solids are DEM particles, so TFM packing, friction and wall models are never evaluated",
        keys: &[
            "ks_model",
            "friction_model",
            "phi_w",
            "phi",
            "e_w",
            "c_e",
            "c_f",
            "ep_star",
            "kt_type",
            "bc_jj_ps",
            "bc_jj_m",
            "bc_thetaw_m",
            "bc_theta_m",
            "bc_uw_s",
            "bc_vw_s",
            "bc_ww_s",
            "ic_p_star",
            "ic_l_scale",
            "close_packed",
        ],
    },
    Irrelevant {
        reason: "DEM neighbour-search tuning: polydem's Verlet list finds every touching pair whatever these are (MFiX's fixed-interval list can miss fast pairs; polydem's cannot)",
        keys: &[
            "desgridsearch_imax",
            "desgridsearch_jmax",
            "desgridsearch_kmax",
            "neighbor_search_n",
            "neighbor_search_rad_ratio",
            "factor_rlm",
            "des_neighbor_search",
            "ic_des_fit_to_region",
            "des_report_mass_interp",
        ],
    },
    Irrelevant {
        reason: "residuals, linear-solver tolerances and iteration controls of the fluid solver: there is no fluid solve",
        keys: &[
            "tol_resid",
            "tol_resid_th",
            "tol_resid_x",
            "tol_diverge",
            "max_nit",
            "norm_g",
            "norm_s",
            "leq_method",
            "leq_it",
            "leq_sweep",
            "leq_tol",
            "leq_pc",
            "discretize",
            "ur_fac",
            "def_cor",
            "chi_scheme",
            "max_inlet_vel_fac",
            "group_resid",
            "report_neg_density",
        ],
    },
    Irrelevant {
        reason: "output files, logging and VTK styling: polydem writes its own outputs (the frame interval comes from vtk_dt)",
        keys: &[
            "res_dt",
            "res_backup_dt",
            "res_backups",
            "spx_dt",
            "out_dt",
            "usr_dt",
            "nlog",
            "full_log",
            "time_dependent_filename",
            "vtk_x_w",
            "vtk_x_e",
            "vtk_y_s",
            "vtk_y_n",
            "vtk_z_b",
            "vtk_z_t",
            "vtk_filebase",
            "vtk_nxs",
            "vtk_nys",
            "vtk_nzs",
            "vtk_part_diameter",
            "vtk_part_vel",
            "vtk_part_angular_vel",
            "vtk_part_orientation",
            "vtk_part_phase_id",
            "vtk_part_id",
            "vtk_part_rank",
            "vtk_part_density",
            "vtk_part_temp",
            "vtk_part_usr_var",
            "vtk_part_cohesion",
            "vtk_select_mode",
            "vtk_slice_tol",
            "vtk_domain_decomposition",
            "vtk_ep_g",
            "vtk_p_g",
            "vtk_vel_g",
            "vtk_vel_s",
            "vtk_rop_s",
            "vtk_t_g",
            "vtk_t_s",
            "vtk_theta_m",
            "write_part_out",
            "print_des_data",
            "des_output_type",
            "report_mass_balance_dt",
            "phase4_report",
            "report_best_domain_size",
            "enable_dmp_log",
            "dbgprn_layout",
            "project_version",
        ],
    },
    Irrelevant {
        reason: "parallel decomposition and batch-queue control: polydem's results are identical on any thread count",
        keys: &[
            "nodesi",
            "nodesj",
            "nodesk",
            "chk_batchq_end",
            "batch_wallclock",
            "term_buffer",
            "bdist_io",
            "bstart_with_one_res",
            "solver_statistics",
        ],
    },
];

/// Keywords refused when set (with the reason), whatever their value: features polydem
/// does not have.
pub const REFUSED: &[(&str, &str)] = &[
    (
        "monitor_t_p",
        "particle temperature: polydem solves no energy equation",
    ),
    (
        "monitor_x_p",
        "particle species: polydem solves no species equations",
    ),
    (
        "monitor_des_usr_var",
        "user particle variables need MFiX's user routines (usr*.f)",
    ),
    (
        "monitor_part_rrate",
        "particle reaction rates: polydem has no chemistry",
    ),
    (
        "monitor_part_residence_time",
        "particle residence time is not tracked by polydem",
    ),
    (
        "monitor_tavg",
        "time-averaged monitors (_tavg.csv) are not written; average the CSV's rows",
    ),
    (
        "monitor_tavg_start",
        "time-averaged monitors (_tavg.csv) are not written; average the CSV's rows",
    ),
    (
        "monitor_tavg_reset_dt",
        "time-averaged monitors (_tavg.csv) are not written; average the CSV's rows",
    ),
    (
        "monitor_ep_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_ro_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_p_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_u_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_v_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_w_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_t_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_mw_mix_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_x_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_y_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_k_turb_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_e_turb_g",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_ep_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_rop_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_ro_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_p_star",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_p_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_u_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_v_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_w_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_t_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_x_s",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_theta_m",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_scalar",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_rrate",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_fluid_rrate",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "monitor_des_rrate",
        "a cell-field monitor variable: it needs MFiX's Eulerian fields (polydem's monitors are particle monitors, types 101–110)",
    ),
    (
        "cg_stat_wt",
        "coarse-grained DEM (CGDEM) is not supported: polydem particles are real particles",
    ),
    (
        "cgdem",
        "coarse-grained DEM (CGDEM) is not supported: polydem particles are real particles",
    ),
    ("van_der_waals", "cohesion (van der Waals) is not supported"),
    (
        "hamaker_constant",
        "cohesion (van der Waals) is not supported",
    ),
    (
        "des_usr_var_size",
        "user particle variables need MFiX's user routines (usr*.f), which polydem cannot run",
    ),
    (
        "bc_jet_g0",
        "time-dependent gas jets need the fluid, which polydem does not solve",
    ),
    (
        "quadric_form",
        "quadric-surface geometry is built procedurally by MFiX; export it as STL (MFiX GUI: Geometry, export) and set use_stl = .True.",
    ),
];

/// Is `key` known (used, irrelevant or refused)?
pub fn is_known(key: &str) -> bool {
    USED.contains(&key) || irrelevant_reason(key).is_some() || refusal(key).is_some()
}

/// The reason `key` cannot change a pure-DEM result, if it is in that table.
pub fn irrelevant_reason(key: &str) -> Option<&'static str> {
    IRRELEVANT
        .iter()
        .find(|g| g.keys.contains(&key))
        .map(|g| g.reason)
}

/// The reason `key` is refused, if it is.
pub fn refusal(key: &str) -> Option<&'static str> {
    REFUSED.iter().find(|(k, _)| *k == key).map(|(_, r)| *r)
}

/// The known keyword nearest to `key` (Levenshtein distance on the names).
pub fn nearest(key: &str) -> &'static str {
    USED.iter()
        .copied()
        .chain(IRRELEVANT.iter().flat_map(|g| g.keys.iter().copied()))
        .chain(REFUSED.iter().map(|(k, _)| *k))
        .min_by_key(|k| (strsim::levenshtein(key, k), *k))
        .unwrap_or("tstop")
}

/// The table of irrelevant keywords as Markdown (README's table is checked against it).
pub fn irrelevant_table_markdown() -> String {
    let mut s = String::from("| keywords | why they cannot change a pure-DEM run |\n|---|---|\n");
    for g in IRRELEVANT {
        let keys: Vec<String> = g.keys.iter().map(|k| format!("`{k}`")).collect();
        s.push_str(&format!("| {} | {} |\n", keys.join(", "), g.reason));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_keyword_is_in_two_lists() {
        let mut all: Vec<&str> = USED.to_vec();
        all.extend(IRRELEVANT.iter().flat_map(|g| g.keys.iter().copied()));
        all.extend(REFUSED.iter().map(|(k, _)| *k));
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n, "a keyword is listed twice");
        assert!(all.iter().all(|k| *k == k.to_ascii_lowercase()));
    }

    #[test]
    fn nearest_finds_a_typo() {
        assert_eq!(nearest("tsotp"), "tstop");
        assert_eq!(nearest("des_en_inptu"), "des_en_input");
        assert_eq!(nearest("kn_ww"), "kn_w");
    }
}
