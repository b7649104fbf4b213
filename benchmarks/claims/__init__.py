"""The claims report (benchmarks/paper_claims.py runs it), as a package: one module per group of
statements that share measurements -- `silo` (P1, P2, P10, B1-B3, B6), `sweep` (P3, P4, P11), `phases`
(P5, P6, P12, B4, B5), `critical` (P7-P9, P13), `dimension` (P14) -- with `common` (rules, campaigns, numbers, the Claim
and Report records) and `write` (the report's files). In each group module a statement is measured,
drawn and written apart: `measure_*` returns its numbers (a dict), `draw_*` its figure from those numbers
alone, `write_*` its Claim (text, tables, verdict) from them and the figure's name; `claim_*` chains the
three. STATEMENTS is the registry: the report's
statements in their order, each with where the paper makes it (or "none: ..." for a check beyond the
paper), the campaigns that measure it and its figure; the report checks that it made exactly these,
and the tests take their ids and figure names from it."""

from dataclasses import dataclass


@dataclass(frozen=True)
class Statement:
    id: str
    paper_location: str
    campaigns: tuple
    figure: str


STATEMENTS = [
    Statement("P1", "§2 (The SAM), paragraph on the walls and the p.d.f. of W; experiments: §1 (Introduction), first paragraph",
              ("silo_rc_L",), "P1_relstd"),
    Statement("P2", "§2 (The SAM), paragraph on the walls and the p.d.f. of W (its last sentence)",
              ("silo_rc_L",), "P2_tail"),
    Statement("P3", "§2 (The SAM), paragraph on perturbing R_c",
              ("sweep_L",), "P3_delta_vs_dRc"),
    Statement("P4", "§2 (The SAM), paragraph on perturbing R_c",
              ("sweep_L",), "P4_P_delta"),
    Statement("P5", "§3 (Stick-slip motion), paragraph on the two phases",
              ("scan_b_p", "traces",), "P5_phases_b"),
    Statement("P6", "§3 (Stick-slip motion), paragraph on the two phases",
              ("scan_b_p", "scan_rc",), "P6_critical_curves"),
    Statement("P7", "§3 (Stick-slip motion), last paragraph",
              ("critical",), "P7_P_tau"),
    Statement("P8", "§3 (Stick-slip motion), last paragraph",
              ("critical", "critical_deep", "critical_third"), "P8_tau_mean"),
    Statement("P9", "§3 (Stick-slip motion), last paragraph",
              ("critical", "critical_deep", "critical_third"), "P9_slope"),
    Statement("P10", "§2 (The SAM), paragraph after the slip rule",
              ("silo_rc_L",), "P10_static_avalanche"),
    Statement("P11", "§2 (The SAM), paragraph on perturbing R_c",
              ("sweep_L",), "P3_delta_vs_dRc"),
    Statement("P12", "§1 (Introduction), the stick-slip experiments; §3 (Stick-slip motion), the piston's F(t)",
              ("traces",), "P5_phases_b"),
    Statement("P13", "§3 (Stick-slip motion), last paragraph",
              ("traces", "critical_deep"), "P13_random_walk"),
    Statement("P14", "§2 (The SAM), first paragraph (where the model is kept to two dimensions)",
              ("dimension", "dimension_sweep"), "P14_dimension"),
    Statement("P15", "§2 (The SAM), paragraph on the stress-path network (before perturbing R_c)",
              ("sweep_L",), "P3_delta_vs_dRc"),
    Statement("P16", "§3 (Stick-slip motion), paragraph on the walls' jamming ability",
              ("jamming",), "P16_jamming"),
    Statement("P17", "§1 (Introduction), paragraph on arching",
              ("silo_rc_L",), "P17_stress_paths"),
    Statement("B1", "none: §1 recalls Janssen's effect as the known background",
              ("silo_rc_L",), "B1_janssen"),
    Statement("B2", "none: §1 recalls Janssen's effect as background only",
              ("silo_rc_L",), "B2_lambda_arching"),
    Statement("B3", "none: the q-model of Liu, Coppersmith et al. that §2 extends, without the slip rule",
              ("janssen_qmodel",), "B3_lambda_qmodel"),
    Statement("B4", "none: §3 names the curves α_c(p), not their direction",
              ("scan_b_p",), "B4_alpha_c_p"),
    Statement("B5", "none: §3 names the curves α_c(R_c), not their direction or extent",
              ("scan_rc",), "B5_alpha_c_Rc"),
    Statement("B6", "none: §1 recalls Janssen's effect as the known background",
              ("silo_rc_L",), "B1_janssen"),
]

# statements measured by campaigns of their own, which `paper_claims.py --only` can report alone
SEPARATE = ("P14",)
