//! The paper's published numbers, typed in once from its tables and text.
//!
//! Columns follow [`Setup::all`](super::experiments::Setup::all): open GPF N = 5, 10,
//! 20, open LPF, constrained GPF, constrained LPF. `None` is the paper's "--".

/// Table Bases, rows in the order of
/// [`BASES_FAULTS`](super::experiments::BASES_FAULTS): per column `(R, R*)`.
pub const TABLE_BASES: [[(f64, Option<f64>); 12]; 7] = {
    const fn n(r: f64) -> (f64, Option<f64>) {
        (r, None)
    }
    const fn c(r: f64, s: f64) -> (f64, Option<f64>) {
        (r, Some(s))
    }
    [
        [n(10.), n(10.), n(8.), n(2.), n(10.), n(8.), n(6.), n(6.), n(5.), n(0.), n(4.), n(5.)],
        [
            c(11., 1.),
            c(10., 1.),
            c(9., 1.),
            c(3., 1.),
            c(10., 1.),
            c(9., 1.),
            c(7., 1.),
            c(6., 1.),
            c(6., 1.),
            c(0., 0.),
            c(0., 0.),
            c(5., 0.),
        ],
        [
            c(12., 1.),
            c(9., 1.),
            c(10., 1.),
            c(1., 1.),
            c(10., 1.),
            c(9., 1.),
            c(8., 1.),
            c(8., 1.),
            c(6., 1.),
            c(0., 0.),
            c(1., 0.),
            c(5., 1.),
        ],
        [
            c(12., 1.),
            c(11., 1.),
            c(9., 1.),
            c(1., 1.),
            c(9., 1.),
            c(9., 1.),
            c(7., 1.),
            c(7., 1.),
            c(5., 1.),
            c(0., 0.),
            c(1., 1.),
            c(4., 1.),
        ],
        [
            c(11., 7.5),
            c(11., 6.5),
            c(9., 5.5),
            c(1., 1.),
            c(9., 5.),
            c(9., 6.),
            c(7., 6.),
            c(7., 5.),
            c(5., 3.),
            c(0., 0.),
            c(2., 0.),
            c(4., 3.),
        ],
        [
            c(12., 7.),
            c(11., 7.),
            c(9., 6.),
            c(2., 1.),
            c(8., 5.),
            c(9., 5.),
            c(7., 6.),
            c(5., 4.),
            c(5., 4.),
            c(0., 0.),
            c(0., 2.),
            c(3., 2.),
        ],
        [
            c(12., 9.),
            c(11., 6.),
            c(9., 5.),
            c(2., 2.),
            c(5., 5.),
            c(8., 5.),
            c(7., 6.),
            c(7., 5.),
            c(6., 3.),
            c(0., 0.),
            c(0., 0.5),
            c(2., 1.),
        ],
    ]
};

/// Table AAPD: the % difference of T_P's median against T_R's and against the best
/// T_R*'s, rows N = 5, 10, 20; per arena and algorithm `(vs T_R, vs T_R*)`, columns open
/// GPF, open LPF, constrained GPF, constrained LPF.
pub const TABLE_AAPD: [[(Option<f64>, Option<f64>); 4]; 3] = [
    [(Some(64.), Some(-6.)), (Some(-60.), Some(-78.)), (Some(76.), Some(-16.)), (None, None)],
    [(Some(110.), Some(-3.)), (Some(109.), Some(-1.)), (Some(65.), Some(-1.)), (Some(950.), Some(50.))],
    [(Some(137.), Some(6.)), (Some(209.), Some(3.)), (Some(96.), Some(20.)), (Some(100.), Some(16.))],
];

/// Fig AAPD_Dets: the median delta of AAPD's motor detections.
pub const MEDIAN_DELTA_MOTOR: f64 = 0.63;
/// Fig AAPD_Dets: the median delta of AAPD's sensor detections.
pub const MEDIAN_DELTA_SENSOR: f64 = 0.52;

/// The range of T_P against the best T_R* the paper states ("as low as -16% and as high
/// as +50%").
pub const TP_VS_BEST_TR_STAR_RANGE: (f64, f64) = (-16.0, 50.0);

/// The paper's T_P* optimum band ("typically in the range 0.6 < d0 < 0.8"), taken
/// inclusive of its ends on our 0.1 grid.
pub const TP_STAR_OPTIMUM: (f64, f64) = (0.6, 0.8);

/// Table AAPD's entry for a setup index of [`Setup::all`](super::experiments::Setup::all).
pub fn table_aapd(setup_index: usize) -> (Option<f64>, Option<f64>) {
    let (group, n) = (setup_index / 3, setup_index % 3);
    TABLE_AAPD[n][group]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows and sentences of the paper's LaTeX source that the constants above come
    /// from, copied verbatim (the file's header says from where).
    const TEX: &str = include_str!("../../tests/data/paper-excerpt.tex");

    fn fmt(v: f64) -> String {
        format!("{v}")
    }

    fn cell(v: Option<f64>, signed: bool) -> String {
        match v {
            None => "--".into(),
            Some(v) if signed && v >= 0.0 => format!("+{v}"),
            Some(v) => fmt(v),
        }
    }

    /// A table row of the .tex source, split into trimmed cells.
    fn tex_rows(tex: &str, first: &str) -> Vec<String> {
        let line = tex
            .lines()
            .map(str::trim)
            .find(|l| l.starts_with(first))
            .unwrap_or_else(|| panic!("no row starting {first:?} in the paper"));
        line.trim_end_matches("\\\\").split('&').map(|c| c.trim().to_string()).collect()
    }

    #[test]
    fn the_numbers_match_the_papers_tables() {
        let heads = ["None", "M, 20\\%", "M, 40\\%", "M, 60\\%", "S, 20\\%", "S, 40\\%", "S, 60\\%"];
        for (row, head) in heads.iter().enumerate() {
            let cells = tex_rows(TEX, &format!("{head} &"));
            let ours: Vec<String> =
                TABLE_BASES[row].iter().flat_map(|(r, s)| [fmt(*r), cell(*s, false)]).collect();
            assert_eq!(cells[1..], ours[..], "Table Bases row {head}");
        }
        for (n, head) in ["N = 5}", "N = 10}", "N = 20}"].iter().enumerate() {
            let cells = tex_rows(TEX, &format!("\\multicolumn{{1}}{{|c|}}{{{head} &"));
            let ours: Vec<String> =
                TABLE_AAPD[n].iter().flat_map(|(a, b)| [cell(*a, true), cell(*b, true)]).collect();
            assert_eq!(cells[1..], ours[..], "Table AAPD row {head}");
        }
        assert!(TEX.contains("median $\\delta = 0.63$"));
        assert!(TEX.contains("median $\\delta = 0.52$"));
        assert!(TEX.contains("as low as -16\\% and as high as +50\\%"));
    }
}
