"""The claims report (benchmarks/paper_claims.py runs it), as a package: one module per group of
statements that share measurements -- `silo` (P1, P2, P10, P17, B1-B3, B6), `sweep` (P3, P4, P11, P15),
`phases` (P5, P6, P12, P16, B4, B5), `critical` (P7-P9, P13), `dimension` (P14) -- with `common` (rules,
campaigns, numbers, the JSON of measurements, the Claim and Report records) and `write` (the report's
files).

A group (GROUPS) is a measurement: `needs` (its campaigns) and `measure(rows, plans, quick)`, which
returns a record of numbers with their errors and labels, no verdict words; `draw(plt, record, words)`
gives its figures. A statement (STATEMENTS, the report's order) is one claim of the paper, or a check
beyond it: where the paper makes it, its campaigns, its figure, its group, `judge(record)` (its words,
from sam_cli.limits' rules only) and `write(record, words)` (its Claim). paper_claims.py measures every
group, writes the records to a JSON file, then judges, draws and writes from that file alone, so that
the verdicts and figures can be remade from it in seconds and a test can judge synthetic records."""

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Group:
    name: str
    needs: tuple  # the campaigns of configs/paper/ it reads
    measure: Callable  # (rows {campaign: rows}, plans {campaign: plan}, quick) -> record
    draw: Callable = None  # (plt, record, {statement id: words}) -> {figure name: figure}


@dataclass(frozen=True)
class Statement:
    id: str
    paper_location: str
    campaigns: tuple
    figure: str
    group: str = ""
    judge: Callable = None  # record -> {"word": verdict text, ...}
    write: Callable = None  # (record, words) -> Claim


_PLACES = [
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


from benchmarks.claims import critical, dimension, phases, silo, sweep  # noqa: E402  (the groups' code)

GROUPS = {g.name: g for g in (
    Group("relstd", ("silo_rc_L", "janssen_qmodel"), silo.measure_relstd, lambda plt, m, w: {"P1_relstd": silo.draw_relstd(plt, m)}),
    Group("tail", ("silo_rc_L",), silo.measure_tail, lambda plt, m, w: {"P2_tail": silo.draw_tail(plt, m, w["P2"])}),
    Group("perturb", ("sweep_L",), sweep.measure_perturb, lambda plt, m, w: {"P3_delta_vs_dRc": sweep.draw_perturb(plt, m)}),
    Group("delta", ("sweep_L",), sweep.measure_delta, lambda plt, m, w: {"P4_P_delta": sweep.draw_delta(plt, m)}),
    Group("phases", ("scan_b_p", "scan_rc", "traces"), phases.measure_phases, lambda plt, m, w: phases.draw_phases(plt, m)),
    Group("tau_law", ("critical",), critical.measure_tau_law, lambda plt, m, w: {"P7_P_tau": critical.draw_tau_law(plt, m)}),
    Group("mean_laws", ("critical", "critical_deep", "critical_third"), critical.measure_mean_laws,
          lambda plt, m, w: {law[-1]: critical.draw_mean_law(plt, m[law[0]], law[0]) for law in critical.LAWS}),
    Group("avalanche", ("silo_rc_L",), silo.measure_avalanche,
          lambda plt, m, w: {"P10_static_avalanche": silo.draw_avalanche(plt, m)}),
    Group("sometimes", ("sweep_L",), sweep.measure_sometimes),
    Group("irregular", ("traces",), phases.measure_irregular),
    Group("random_walk", ("traces", "critical_deep"), critical.measure_random_walk,
          lambda plt, m, w: {"P13_random_walk": critical.draw_random_walk(plt, m)}),
    Group("dimension", ("dimension", "dimension_sweep"), dimension.measure_dimension,
          lambda plt, m, w: {"P14_dimension": dimension.draw_dimension(plt, m)}),
    Group("likely", ("sweep_L",), sweep.measure_likely),
    Group("jamming", ("jamming",), phases.measure_jamming, lambda plt, m, w: {"P16_jamming": phases.draw_jamming(plt, m)}),
    Group("paths", ("silo_rc_L",), silo.measure_paths, lambda plt, m, w: {"P17_stress_paths": silo.draw_paths(plt, m)}),
    Group("janssen", ("silo_rc_L", "janssen_qmodel"), silo.measure_janssen, lambda plt, m, w: silo.draw_janssen(plt, m)),
)}


def _of(group, judge, write):
    return dict(group=group, judge=judge, write=write)


_CODE = {
    "P1": _of("relstd", silo.judge_relstd, silo.write_relstd),
    "P2": _of("tail", silo.judge_tail, silo.write_tail),
    "P3": _of("perturb", sweep.judge_perturb, sweep.write_perturb),
    "P4": _of("delta", sweep.judge_delta, sweep.write_delta),
    **{k: _of("phases", lambda m, k=k: phases.judge_phases(m)[k], lambda m, w, k=k: phases.write_phases(m, phases.judge_phases(m) | {k: w}, k))
       for k in ("P5", "P6", "B4", "B5")},
    "P7": _of("tau_law", critical.judge_tau_law, critical.write_tau_law),
    **{k: _of("mean_laws", lambda m, k=k: critical.judge_mean_law(m[k]), lambda m, w, k=k: critical.write_mean_law(m[k], w, k))
       for k in ("P8", "P9")},
    "P10": _of("avalanche", silo.judge_avalanche, silo.write_avalanche),
    "P11": _of("sometimes", sweep.judge_sometimes, sweep.write_sometimes),
    "P12": _of("irregular", phases.judge_irregular, lambda m, w: phases.write_irregular(m, w, "P5_phases_b")),
    "P13": _of("random_walk", critical.judge_random_walk, critical.write_random_walk),
    "P14": _of("dimension", dimension.judge_dimension, lambda m, w: dimension.write_dimension(m, w, "P14_dimension")),
    "P15": _of("likely", sweep.judge_likely, sweep.write_likely),
    "P16": _of("jamming", phases.judge_jamming, lambda m, w: phases.write_jamming(m, w, "P16_jamming")),
    "P17": _of("paths", silo.judge_paths, silo.write_paths),
    **{k: _of("janssen", lambda m, k=k: silo.judge_janssen(m)[k], lambda m, w, k=k: silo.write_janssen(m, silo.judge_janssen(m) | {k: w}, k))
       for k in ("B1", "B2", "B3", "B6")},
}

STATEMENTS = [Statement(s.id, s.paper_location, s.campaigns, s.figure, **_CODE[s.id]) for s in _PLACES]
