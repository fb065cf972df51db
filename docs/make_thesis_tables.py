"""Write docs/thesis_cases.md: the thesis's chapter 3 and 4 tables reproduced by running the
framework on the netlists in models/, beside the thesis's numbers and the independent values
of tests/reference/thesis_cases.json.

    python docs/make_thesis_tables.py > docs/thesis_cases.md          # about a minute
    python docs/make_thesis_tables.py --no-benchmark > ...            # skip the benchmark run

Every number in the framework columns is computed here, by the same calls a user makes; nothing
is copied. Cases the engine cannot run print the error instead of a number.
"""
from __future__ import annotations

import argparse
import ast
import json
import math
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import regshock_net as rn

sys.path.insert(0, str(Path(__file__).resolve().parent))

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"
SHARED = ROOT / "tests" / "reference" / "thesis_cases.json"     # shipped in the repository
K_42 = 0.114 * 0.02 * 2 * math.pi / (0.025 * 10)     # V s/rad: V_max = 0.36004317 f (finding 4)



def netlist_of_test(test_file: str, name: str) -> str:
    """The netlist text a test module holds as NAME = \"\"\"...\"\"\" (a probe runs the case the test pins)."""
    return (ROOT / "tests" / test_file).read_text().split(f'{name} = """')[1].split('"""')[0]

def reference_cases() -> dict:
    """id -> (thesis, independent, unit, full precision?, verdict): tests/reference/thesis_cases.json
    (else the frozen copy in tests/thesis/test_thesis_ch3_ch4.py)."""
    if SHARED.exists():
        return {c["id"]: (c["thesis"], c["independent"], c["unit"], c["precision"].startswith("full"),
                          c["verdict"]) for c in json.loads(SHARED.read_text())["cases"]}
    tree = ast.parse((ROOT / "tests" / "thesis" / "test_thesis_ch3_ch4.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "REFERENCE_CASES":
            return ast.literal_eval(node.value)
    raise SystemExit("no reference values found")


REF = reference_cases()


@lru_cache(maxsize=None)
def steady(model: str, **ov):
    """Steady state of a shipped model with --set overrides; an engine error is returned."""
    try:
        return rn.steady_state(rn.load_netlist(MODELS / model, ov).network)
    except rn.RegshockError as exc:
        return exc


def power(model, element, scale=1.0, **ov):
    r = steady(model, **ov)
    return r if isinstance(r, Exception) else scale * r.mean_power(element)


def sig(x, n=10):
    if isinstance(x, Exception):
        return "error (see Engine issues)"
    if x is None:
        return "-"
    if x == 0:
        return "0"
    return f"{x:.{n}g}"


def rel(got, ref):
    if isinstance(got, Exception) or ref is None:
        return "-"
    if ref == 0:
        return "exact" if got == 0 else f"{got:.1e} (abs)"
    return f"{(got - ref) / abs(ref):+.1e}"


def pct(got, thesis):
    if isinstance(got, Exception) or thesis is None:
        return "-"
    if thesis == 0:
        return "0 = 0" if abs(got) < 1e-12 else "differs"
    return f"{100 * (got - thesis) / abs(thesis):+.2f} %"


def row(cells):
    return "| " + " | ".join(str(c) for c in cells) + " |"


def header(cols):
    return row(cols) + "\n" + row(["---"] * len(cols))


def cmd(model, **ov):
    sets = "".join(f" --set {k}={v:g}" for k, v in ov.items())
    return f"`regshock simulate models/{model}{sets} --json`"


def ref(case_id):
    th, ind, unit, full, verdict = REF[case_id]
    return th, ind, full, verdict


# ---------------------------------------------------------------------------------------------

def table_velocity(lines, title, key, values, fixed):
    lines.append(header(["case", "P_e MMR: thesis", "framework", "independent", "fw vs indep.",
                         "fw vs thesis", "P_e linear: thesis", "framework", "independent",
                         "fw vs indep.", "command (MMR; linear: `_linear.yaml`)"]))
    for v in values:
        ov = {**fixed, key: v}
        name = {"c_e": "ce", "J_g": "Jg"}[key]
        mmr_id, lin_id = f"{title}/{name}={v:g}/P_e_MMR", f"{title}/{name}={v:g}/P_e_lin"
        m = power("mmr_rig_velocity.yaml", "load", **ov)
        li = power("mmr_rig_velocity_linear.yaml", "load", **ov)
        tm, im, _, _ = ref(mmr_id)
        tl, il, _, _ = ref(lin_id)
        lines.append(row([f"{key} = {v:g}", tm, sig(m), sig(im), rel(m, im), pct(m, tm), tl, sig(li), sig(il),
                          rel(li, il), cmd("mmr_rig_velocity.yaml", **ov)]))


def table_torque(lines, title, key, values, fixed):
    lines.append(header(["case", "quantity [mW]", "thesis", "framework", "independent", "fw vs indep.",
                         "fw vs thesis", "command"]))
    for v in values:
        ov = {**fixed, key: v}
        name = {"c_e": "ce", "J_g": "Jg"}[key]
        for q, model, element in (("P_e_MMR", "mmr_rig_torque.yaml", "electrical"),
                                  ("P_m_MMR", "mmr_rig_torque.yaml", "mechanical"),
                                  ("P_e_lin", "mmr_rig_torque_linear.yaml", "electrical"),
                                  ("P_m_lin", "mmr_rig_torque_linear.yaml", "mechanical")):
            got = power(model, element, 1e3, **ov)
            th, ind, _, _ = ref(f"{title}/{name}={v:g}/{q}")
            label = {"P_e_MMR": "P_e (MMR)", "P_m_MMR": "P_m (MMR)", "P_e_lin": "P_e (linear)",
                     "P_m_lin": "P_m (linear)"}[q]
            lines.append(row([f"{key} = {v:g}", label, th, sig(got),
                              sig(ind), rel(got, ind), pct(got, th), cmd(model, **ov)]))


def vdc_eq_4_11(V, D=0.7):
    if V <= D:
        return 0.0
    return 2 / math.pi * (math.sqrt(V * V - D * D) + D * math.asin(D / V)) - D


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-benchmark", action="store_true")
    args = ap.parse_args(argv)
    L: list[str] = []
    P = L.append
    P("# The thesis's chapter 3 and 4 tables, reproduced")
    P("")
    P("Generated by `python docs/make_thesis_tables.py > docs/thesis_cases.md` from the netlists in")
    P("`models/`: every *framework* number below is computed by regshock_net in periodic steady state")
    P("(`steady_state`: shooting on the event-exact period map, one period averaged). *Thesis* is the")
    P("number printed in the thesis; *independent* is the value of `tests/reference/thesis_cases.json`,")
    P("computed without this project (closed forms and a separate event-driven scipy integrator,")
    P("cross-checked with ngspice), under the interpretation of `tests/reference/thesis_cases.md`. \"fw vs")
    P("indep.\" is the relative difference to the independent value, \"fw vs thesis\" the percentage")
    P("difference to the thesis. The same comparisons are asserted by `tests/thesis/test_thesis_ch3_ch4.py`")
    P("(1e-6 relative for full-precision references, rounding to the 6 given figures otherwise).")
    P("Every row gives the one command that reproduces it (`mean_power` of the named element in the")
    P("JSON; powers in W, Tables 3-5 and 3-6 in mW).")
    P("")
    P("What the thesis really used (tests/reference/thesis_cases.md; the parameters of `models/`):")
    P("")
    P("- Velocity source (Tables 3-3, 3-4, 3.3.2): shaft speed 0.55 cos(2 pi t) rad/s, as Appendix")
    P("  A(i) codes it (`l=1.1/2` used as `(l/2pi)*omega*cos(omega t)`), not 2 pi X omega / l = 15.8 rad/s")
    P("  from Table 3-1's X = 10 mm and l = 25 mm; c_m = 0; J_g = 1.21 and c_e = 1 unless varied.")
    P("- Torque source (Tables 3-5, 3-6): T0 = 1 N m at 10 Hz on the primary inertia")
    P("  J_2 = J_ls + J_s + J_l = 0.105 kg m^2 with c_m = 15 N m s/rad on it in both states, base")
    P("  generator inertia J_g = 0.221 (Appendix A(ii)), averages in periodic steady state.")
    P("- Two harmonics (3.4): 1.1 cos(2 pi t) + 1.1 cos(4 pi t) rad/s, J_g = 1.21, c_e = 10.")
    P("- Rectifier (Table 4-2): V_max = 0.3600432 f volts (Table 4-1's k_e X omega 2 pi / l divided")
    P("  by ten), whole-bridge drop V_D = 0.7 V (v_f = 0.35 V on each conducting diode), R_L = 1 ohm,")
    P("  R_i = 0; P_dc = (mean v_out)^2 / R_L (eq 4-13), eta = P_dc / (V_max^2 / 2 R_L) (eq 4-16).")
    P("")

    # --- Table 3-3 / 3-4 -----------------------------------------------------------------------
    P("## Table 3-3: velocity source, varying c_e (J_g = 1.21)")
    P("")
    table_velocity(L, "T3-3", "c_e", [1, 5, 10, 20], {})
    P("")
    P("## Table 3-4: velocity source, varying J_g (c_e = 1)")
    P("")
    table_velocity(L, "T3-4", "J_g", [0.121, 1.21, 3.21, 5.21], {"c_e": 1})
    P("")
    P("All 16 values reproduce the thesis within 0.03 %. The linear column is c_e W^2 / 2 exactly.")
    P("")

    # --- 3.3.2 text -------------------------------------------------------------------------------
    P("## Section 3.3.2: improvement, disengaged fractions, switching instants")
    P("")
    P(header(["quantity", "thesis", "framework", "independent", "fw vs indep.", "closed form", "command"]))
    m = power("mmr_rig_velocity.yaml", "load", c_e=1)
    li = power("mmr_rig_velocity_linear.yaml", "load", c_e=1)
    imp = 100 * (m / li - 1)
    th, ind, _, _ = ref("S3.3.2/improvement/ce=1")
    P(row(["improvement of P_e, c_e = 1 [%]", th, sig(imp, 7), ind, rel(imp, ind), "-",
           cmd("mmr_rig_velocity.yaml", c_e=1) + " and `_linear`"]))
    for f, label in ((1, "1 Hz"), (4, "4 Hz"), (5, "5 Hz")):
        r = steady("mmr_rig_velocity.yaml", c_e=1, f=f, W=0.55 * f)
        dis = 1 - sum(s["on_fraction"] for s in r.switch_summary().values())
        th, ind, _, _ = ref(f"S3.3.2/disfrac/f={f}/ce=1")
        P(row([f"disengaged fraction, {label}, shaft 0.55 f rad/s", th, sig(dis, 7), ind, rel(dis, ind), "-",
               cmd("mmr_rig_velocity.yaml", c_e=1, f=f, W=0.55 * f) + " (1 - sum of on_fraction)"]))
    for ce in (1, 10):
        (t_off, t_on), *_ = steady("mmr_rig_velocity.yaml", c_e=ce).switching_instants("rectifier")
        w = 2 * math.pi
        t1 = math.atan(ce / (w * 1.21)) / w
        for name, got, closed in (("t1", t_off, t1), ("t2", t_on, None)):
            _, ind, _, _ = ref(f"S3.3.2/t1t2/ce={ce}/{name}")
            P(row([f"{name}, c_e = {ce} [s]", "-", sig(got, 12), ind, rel(got, ind),
                   f"{closed:.12g} (eq 3-43; differs by {abs(got - closed):.1e} s)" if closed else
                   "eq 3-50 (checked to 1e-10 s in the tests)",
                   cmd("mmr_rig_velocity.yaml", c_e=ce) + " (events)"]))
    P("")
    P("t1 agrees with eq 3-43, t1 = atan(c_e / (omega J_g)) / omega, to rounding here and to 1e-10 s")
    P("over the cases of `tests/sim/test_switching.py`, which also checks t2 against eq 3-50 (solved")
    P("independently with brentq) and the energy identity eq 3-69 (the load's energy over a")
    P("disengaged interval equals 0.5 J_g (w_off^2 - w_on^2), to 1e-11).")
    P("")

    # --- Table 3-5 / 3-6 ---------------------------------------------------------------------------
    P("## Table 3-5: torque source, varying c_e (J_g = 0.221)")
    P("")
    table_torque(L, "T3-5", "c_e", [1, 5, 10], {})
    P("")
    P("## Table 3-6: torque source, varying J_g (c_e = 10)")
    P("")
    table_torque(L, "T3-6", "J_g", [0.221, 1.21, 2.21], {"c_e": 10})
    P("")
    P("## Section 3.3.3: \"27.5 % better\"")
    P("")
    P(header(["quantity", "thesis", "framework", "independent", "fw vs indep."]))
    pe_m = power("mmr_rig_torque.yaml", "electrical", 1e3, c_e=10)
    pe_l = power("mmr_rig_torque_linear.yaml", "electrical", 1e3, c_e=10)
    pm_l = power("mmr_rig_torque_linear.yaml", "mechanical", 1e3, c_e=10)
    for qid, label, got in (("S3.3.3/gain_rel_MMR", "(P_e MMR - P_e lin) / P_e MMR, c_e = 10 [%]",
                             100 * (pe_m - pe_l) / pe_m),
                            ("S3.3.3/gain_rel_lin", "(P_e MMR - P_e lin) / P_e lin, c_e = 10 [%]",
                             100 * (pe_m - pe_l) / pe_l),
                            ("S3.3.3/P_m_lin", "P_m linear, c_e = 10 [mW]", pm_l)):
        th, ind, _, _ = ref(qid)
        P(row([label, th, sig(got, 7), ind, rel(got, ind)]))
    P("")

    # --- 3.4 -----------------------------------------------------------------------------------------
    P("## Section 3.4: two harmonics (1 and 2 Hz, 1.1 rad/s each, in phase)")
    P("")
    P(header(["c_e", "quantity", "thesis", "framework", "independent", "fw vs indep.", "command"]))
    for ce in (10, 1):
        mm = steady("mmr_rig_two_harmonics.yaml", c_e=ce)
        ll = steady("mmr_rig_two_harmonics_linear.yaml", c_e=ce)
        vals = {"P_e_MMR": mm.mean_power("load"), "P_e_lin": ll.mean_power("load")}
        vals["gain"] = 100 * (vals["P_e_MMR"] / vals["P_e_lin"] - 1)
        vals["n_dis"] = float(len(mm.switching_instants("rectifier")))
        for q, label in (("P_e_MMR", "P_e MMR [W]"), ("P_e_lin", "P_e linear [W]"), ("gain", "gain [%]"),
                         ("n_dis", "disengagements per period")):
            th, ind, _, _ = ref(f"S3.4/dual/ce={ce}/{q}")
            P(row([ce, label, "-" if th is None else th, sig(vals[q], 8), ind, rel(vals[q], ind),
                   cmd("mmr_rig_two_harmonics.yaml", c_e=ce) + (" and `_linear`" if q == "gain" else "")]))
        inst = mm.switching_instants("rectifier")
        P(row([ce, "(t_off, t_on) [s]", "-", "; ".join(f"({a:.4f}, {b:.4f})" for a, b in inst), "-", "-", "-"]))
    P("")

    # --- Table 4-2 -------------------------------------------------------------------------------------
    P("## Table 4-2: generator + full-wave diode bridge + load")
    P("")
    P(header(["f [Hz]", "V_max [V]", "P_dc: thesis [W]", "framework", "independent", "fw vs indep.",
              "eq 4-11", "fw vs eq 4-11", "eta: thesis [%]", "framework", "independent", "diode events / period"]))
    for f in (1, 2, 4, 6, 8, 10):
        r = steady("rectifier_bridge.yaml", f=f, k=K_42)
        V = K_42 * 2 * math.pi * f
        vdc = r.mean("dc")
        p_dc = vdc**2 / 1.0
        eta = 100 * p_dc / (V**2 / 2)
        closed = vdc_eq_4_11(V) ** 2
        tp, ip, _, _ = ref(f"T4-2/Vm10R1/f={f}/P_dc")
        te, ie, _, _ = ref(f"T4-2/Vm10R1/f={f}/eta")
        P(row([f, f"{V:.6f}", tp, sig(p_dc), ip, rel(p_dc, ip), sig(closed), rel(p_dc, closed) if closed else
               ("exact" if p_dc == 0 else "-"), te, sig(eta, 8), ie, len(r.events)]))
    P("")
    P("Command for a row (P_dc = (mean v_dc)^2 / R_L from the exact window mean that `--json` prints")
    P("under `nodes`; `load.mean_power` is the total load power, ripple included):")
    P("")
    P("```sh")
    P("regshock simulate models/rectifier_bridge.yaml --set f=4 --json   # nodes.dc.mean, powers, events")
    P("```")
    P("")
    P("The shipped netlist derives k = k_e X (2 pi / lead) / 10 = 0.0573027 V s/rad from Table 4-1's")
    P("k_e = 0.114 V s/rad, X = 20 mm and lead 25 mm, with the factor 1/10 that Table 4-2 implies.")
    P("")
    P("At 1 Hz V_max = 0.36 V < V_D: every diode stays off for the whole period, the AC side floats")
    P("(its potentials read NaN; the EMF p - n is still k w) and P_dc = 0 exactly.")
    P("")

    # --- Tables 6-3, 6-4 ---------------------------------------------------------------------------------
    P("## Tables 6-3 and 6-4: MMR shock absorber in a quarter car (velocity-source road)")
    P("")
    P("`models/quarter_car_mmr.yaml` (and `_linear`): m_s = 240 kg (Table 6-2), k_s = 16 kN/m,")
    P("c_m = 750 N s/m, b_1 = 60 kg, road x_o = 0.05 sin(2 pi t); periodic steady state.")
    P("")
    P(header(["case", "quantity", "thesis [W]", "framework", "independent", "fw vs indep.", "command"]))
    for c_e, b_2 in ((50, 70), (100, 70), (200, 70), (400, 70), (400, 10), (400, 100), (400, 200)):
        table = "T6-3" if b_2 == 70 else "T6-4"
        for kind, model in (("MMR", "quarter_car_mmr.yaml"), ("lin", "quarter_car_mmr_linear.yaml")):
            key = f"{table}/ce={c_e}/ms=240/steady/{kind}" if table == "T6-3" else f"T6-4/b2={b_2}/ms=240/steady/{kind}"
            if f"{key}/P_e" not in REF:
                continue
            r = steady(model, c_e=c_e, b_2=b_2)
            for q, el in (("P_e", "electrical"), ("P_m", "mechanical")):
                got = r if isinstance(r, Exception) else r.mean_power(el)
                th, ind, _, _ = ref(f"{key}/{q}")
                P(row([f"c_e = {c_e}, b_2 = {b_2}, {kind}", q, th, sig(got, 8), ind, rel(got, ind),
                       cmd(model, c_e=c_e, b_2=b_2)]))
    P("")
    P("The start from rest needs a two-stage jump: the road's velocity step reaches the generator")
    P("through the clutch that takes the impulse, which then overruns at once (initial mode: both")
    P("off). Table 6-4's b_2 = 70 row repeats another row (the c_e = 400 row of Table 6-3 is the")
    P("right one) and its b_2 = 200 efficiency is copied too (tests/reference/thesis_cases.md, point 5).")
    P("")

    # --- disagreements ----------------------------------------------------------------------------------
    import make_sweep_tables                      # the parameter tables as `regshock sweep` commands
    P(make_sweep_tables.section())
    P("")
    P("## Disagreements with the thesis, and their causes")
    P("")
    P("1. **Tables 3-3, 3-4 input amplitude.** The text's Table 3-1 (X = 10 mm, l = 25 mm) implies a")
    P("   shaft speed amplitude of 15.8 rad/s; the tables were computed with 0.55 rad/s (Appendix")
    P("   A(i) uses `l = 1.1/2` inside `(l/2pi) omega cos(omega t)`). With 0.55 rad/s all 16 values")
    P("   reproduce to 0.03 %.")
    P("2. **\"53.9 %\" improvement (3.3.2).** The tables' own values give 54.67 % (0.23394 / 0.15125).")
    P("   The disengaged fractions (0.7216, 0.8576, 87.16 %) use c_e = 1, J_g = 1.21; the framework gives")
    P("   0.72158, 0.85716, 0.87195 (the 4 Hz and 5 Hz thesis values are 0.05 % and 0.04 % off).")
    P("3. **Table 3-5, P_m linear at c_e = 1: thesis 10 mW, framework 11.10 mW.** In the linear")
    P("   system both dampers see the same speed, so P_m = (c_m / c_e) P_e = 15 x 0.740 = 11.10 mW;")
    P("   the printed 10 is a slip. The other 23 values of Tables 3-5 and 3-6 are within 2 %. The")
    P("   remaining 0.1-2 % are most likely the thesis's method: Appendix A(ii) integrates a few")
    P("   half cycles from rest with ode45 on a fixed output grid and switches at the first grid point")
    P("   past a sign test (`find(F_generator<0&F_generator>-0.0002)`), while the framework and the")
    P("   reference use the exact periodic orbit (the benchmark below shows the size of the")
    P("   fixed-grid search's error alone: 0.13 % at dt = 1e-4).")
    P("4. **\"27.5 % better\" (3.3.3)** is the gain divided by the MMR value (27.58 %); relative to the")
    P("   linear value, the usual meaning of \"better\", it is 38.08 %.")
    P("5. **Section 3.4: \"8 %\" improvement.** The framework and the reference give 7.32 % at c_e = 10")
    P("   (Table 3-1's value), with the thesis's three disengagements per second. At c_e = 1 the gain")
    P("   would be 118.6 % with two disengagements, so c_e = 10 is what the thesis ran; 8 % is a")
    P("   rounded or window-averaged figure.")
    P("6. **Table 4-2 does not follow from Table 4-1.** Table 4-1 gives V_max = 3.60 f volts and")
    P("   R_L = 10 ohm; every row of Table 4-2 is reproduced by V_max = 0.36004 f, V_D = 0.7 V and")
    P("   R_L = 1 ohm (R_i = 0), with P_dc the DC part (mean v_out)^2 / R_L. The ratio V_D / V_max is")
    P("   thus ten times what Table 4-1 implies. Eq 4-11 itself is right (the framework matches it to")
    P("   1e-10). \"Ideal 81 %\" is 8 / pi^2 = 81.06 %; \"20.25 %\" is the half-wave figure")
    P("   2 / pi^2 = 20.26 %, not a full-wave one.")
    P("")

    # --- engine issues ------------------------------------------------------------------------------------
    P("## Engine issues found while reproducing")
    P("")
    P("Found while writing `tests/sim/test_switching.py`, `tests/thesis/test_thesis_ch3_ch4.py` and")
    P("`tests/components/test_macros.py`. The status is probed each time this page is generated. An open issue")
    P("is pinned by a test marked `xfail(strict=True)` (it fails loudly once fixed, so the mark can")
    P("go); a fixed one is covered by ordinary tests.")
    P("")
    issues = []
    bad = [jg for jg in (1.21, 2.21) if isinstance(steady("mmr_rig_torque.yaml", c_e=10, J_g=jg), Exception)]
    issues.append((
        "Initial mode of the torque-source MMR from rest",
        "`regshock simulate models/mmr_rig_torque.yaml --set c_e=10 --set J_g=1.21` (also J_g = 2.21, "
        "0.3, 1.0)",
        "forward clutch engaged at t = 0 (T' > 0), P_e = 6.86181 mW (reference)",
        "'no switching mode is consistent at t = 0'",
        "`SwitchingLogic._lexicographic` decided whether a guard derivative is zero relative to "
        "|G_i| @ |M^k z| of that row alone. At rest the backward clutch's gap rate is a rounding "
        "residue (-4.7e-16) of terms that are themselves ~1e-16, so it counted as negative and the "
        "consistent mode was rejected. A norm-wise floor (max|G_i| max|M^k z|) accepts it and "
        "reproduces Table 3-6 to 1e-11.",
        not bad, "the T3-6 rows of tests/thesis/test_thesis_ch3_ch4.py"))
    try:
        from regshock_net.components import AngularVelocitySource, Mmr, RotationalDamper
        net = rn.Network("reversal")
        net.add(AngularVelocitySource("shaft", ["w_in", "ground"], waveform=rn.Sine(amplitude=0.55, frequency=1)),
                Mmr("rectifier", ["w_in", "ground", "w_g", "ground"]), RotationalDamper("load", ["w_g", "ground"], c=1))
        rn.simulate(net, 1.0)
        fixed = True
    except rn.RegshockError:
        fixed = False
    issues.append((
        "Events at which every term of a guard vanishes",
        "an MMR driving a pure damper (both clutches switch at each reversal); a bridge with "
        "v_f = 0 (four diodes at each zero crossing); Coulomb friction whose slip ends at v = 0",
        "the simultaneous switch (P = c_e W^2 / 2; P = V_max^2 / 2 R_L), stick or reverse slip",
        "'at t = 0.5 s no mode is consistent for switches none'",
        "`SwitchingLogic.transition` counted a switch as 'at its boundary' when |g_i| <= 1e-7 "
        "|G_i| @ |z|, the same row's own terms; when all of them vanish at the event (a guard "
        "that is one state, or one input component, crossing zero) that scale is as small as g_i, "
        "no switch was at its boundary and the run stopped. With a norm-wise floor all three cases "
        "pass (friction within 1e-10 of solve_ivp).",
        fixed, "test_both_clutches_switch_at_reversal, test_ideal_bridge_all_four_diodes_at_zero_crossing, "
        "test_coulomb_stick_slip_against_solve_ivp in tests/sim/test_switching.py"))
    import numpy as np
    r = rn.simulate(rn.load_netlist(MODELS / "rectifier_bridge.yaml").network, 0.05)
    try:
        got = r.series(["generator.machine.across", "generator.machine.port1.across"], np.array([0.025]))
        fixed = got["generator.machine.across"][0] == got["generator.machine.port1.across"][0]
    except (KeyError, rn.RegshockError):          # refused by name, as an unknown quantity is
        fixed = True
    issues.append((
        "A two-port's `ELEMENT.across` is silently zero",
        "`r.series(['generator.machine.across'], ...)` (the quantity names are `.port1.across`, "
        "`.port2.across`)",
        "a KeyError (as for an unknown name) or the port-1 value", "zeros",
        "`Trajectory._evaluate` falls through to 'an open switch carries no flow' for any element "
        "that is not in the mode's branch table.",
        fixed, "test_two_port_across_without_port_is_not_silently_zero in tests/components/test_macros.py"))
    def runs(**values) -> bool:
        try:
            rn.simulate(rn.load_netlist(MODELS / "mmr_rig_torque.yaml", values).network, 12.0 / values.get("f", 10.0))
            return True
        except rn.RegshockError:
            return False
    issues.append((
        "A micro-scale rig stops with 'no consistent state'",
        "`models/mmr_rig_torque.yaml` with `--set f=1000 --set T0=1e-9` (a nN m torque at a kHz, the "
        "scale of a MEMS harvester)",
        "47 events in 12 ms, as at the thesis's scale",
        "'at an event: no consistent state of switches rectifier.forward, rectifier.backward'",
        "the zero tolerance of a guard had a floor of 1e-12 max|G_i| max|z|, and max|z| included the "
        "exosystem's unit-amplitude sine states, so guards of 1e-12 could never read as crossing. The "
        "floor is now 1e-3 of the guard's rate terms over the mode's fastest time scale, "
        "|G_i M| |z| / rate, which scales with the network.",
        runs(f=1000.0, T0=1e-9), "test_torque_rig_at_odd_scales_agrees_with_the_exact_walk in "
        "tests/sim/test_guard_curves.py (energy balance 4e-15)"))
    issues.append((
        "A generator 1e5 times lighter than the thesis's under a 1e4 load",
        "the same model with `--set J_g=1e-6 --set c_e=1e4` (the generator's own time constant is 1e-10 s)",
        "a run", "'no consistent state' at the first disengagement, t = 0.05 s",
        "the engaged mode's numeric reduction gave the input speed as 1.0000000000001 times the "
        "generator's plus 1.7e-17 of the torque input (the dense solve sees values 1e10 apart), so "
        "the carried slip was -1e-20 where the velocities are 6e-13, which the lexicographic test "
        "read as negative; `J_g = 1e-6` or `c_e = 1e4` alone ran. Potentials that the across laws "
        "fix by themselves (a lock, a velocity source) are now solved from those laws alone, by "
        "Gauss-Jordan elimination on their unit coefficients (`sim/numeric_mode.py`), so the "
        "lock is exact. The mean powers then agree with the rigid-lock closed form "
        "c T0^2 / 2 / ((c_m + c_e)^2 + ((J_2 + J_g) omega)^2) to 4e-15.",
        runs(J_g=1e-6, c_e=1e4), "test_a_light_generator_under_a_heavy_load_locks_both_ways in "
        "tests/sim/test_guard_curves.py"))
    def steady_runs(model: str, **values) -> bool:
        try:
            rn.steady_state(rn.load_netlist(MODELS / model, values).network)
            return True
        except rn.RegshockError:
            return False
    issues.append((
        "The steady state of a light generator under a heavy load stops at t = 0",
        "`regshock simulate models/mmr_rig_torque.yaml --set J_g=1e-3 --set c_e=1e4` (steady_state)",
        "the orbit, whose mean powers are those of the rigid lock, c T0^2 / 2 / ((c_m + c_e)^2 + "
        "((J_2 + J_g) omega)^2)", "'at t = 0: no consistent state of switches'",
        "the orbit starts at a reversal, so the period map's end holds a slip of 1e-15 rad/s that "
        "closes within 1e-14 s at the free generator's deceleration. The start judged the "
        "engagement an impact: its zero tests took the stores' rates as zero, and the time "
        "tolerance of a dependency counted only the dependent store's rate, not the rates of "
        "the stores it sums. The start now carries the rates of the mode the impulse leaves, and "
        "the tolerance adds the drift of the dependency before the event; the powers then agree "
        "with the closed form to 3e-14.",
        steady_runs("mmr_rig_torque.yaml", J_g=1e-3, c_e=1e4),
        "test_steady_state_of_a_light_generator_under_a_heavy_load in tests/sim/test_guard_curves.py"))
    issues.append((
        "Element values 1e10 apart read as a singular network",
        "`models/quarter_car_mmr.yaml` with `--set c_e=1e6 --set b_2=1e-4`",
        "a run; the generator locks both ways, so the MMR is a linear damper c_e and inerter b_2",
        "'the network equations are singular in this mode'",
        "the numeric solve tested the reciprocal condition number of the unscaled network "
        "matrix, whose rows (a 1e-4 inerter law, a 1e6 damper law) are 1e10 apart. The matrix is "
        "now equilibrated by powers of two (exact) before the solve and the test; the mean "
        "generator power agrees with the linear quarter car's closed form to 5e-11.",
        steady_runs("quarter_car_mmr.yaml", c_e=1e6, b_2=1e-4),
        "test_a_quarter_car_with_element_values_1e10_apart_is_not_singular in tests/symbolic/test_numeric_code.py"))
    def transient_runs(model: str, t_end: float, **values) -> bool:
        try:
            rn.simulate(rn.load_netlist(MODELS / model, values).network, t_end)
            return True
        except rn.RegshockError:
            return False
    issues.append((
        "A gap crossing inside its zero tolerance is located a grid step late",
        "`models/quarter_car_2dof_mmr.yaml` with `--set c_e=1e5 --set b_2=1e-3 --t-end 2` (a generator "
        "with a 1e-8 s time constant on the ISO road)",
        "a run whose events hold a guard at zero", "'at an event: no consistent state' at t = 0.913 s",
        "the backward clutch's gap is the difference of the body's and the wheel's speeds (0.3 m/s "
        "each) and crossed zero by less than its zero tolerance (1e-9 of those speeds) within one "
        "grid step; it was flagged a step later, and the root search, seeing a guard already "
        "below zero, put the event at that grid point, 1.2e-9 s late with the gap at -5e-10: the "
        "clutch then needed an impact. The bracketing walk now remembers the step in which each "
        "guard went from above zero to below, and locates the root there.",
        transient_runs("quarter_car_2dof_mmr.yaml", 2.0, c_e=1e5, b_2=1e-3),
        "test_a_crossing_inside_the_zero_tolerance_is_located_where_it_happens in tests/sim/test_guard_curves.py"))
    def coil_bridge_steady() -> bool:
        text = netlist_of_test("sim/test_monodromy.py", "BRIDGE_WITH_COIL")
        try:
            rn.steady_state(rn.loads_netlist(text).network)
            return True
        except rn.RegshockError:
            return False
    issues.append((
        "The steady state of a generator coil feeding a diode bridge is refused",
        "a DC generator with `l_i: 1 mH` on a `bridge_rectifier` with an RC load, 50 Hz (the netlist "
        "BRIDGE_WITH_COIL in tests/sim/test_monodromy.py)",
        "the orbit, equal to a long transient's last period",
        "'steady_state did not converge: no periodic orbit (residual 6.6e-02 after shooting)'",
        "each period of the shooting started afresh from its stores, and the start's impulse-level "
        "LCP, which prefers the rest state, opened the bridge and cut the coil's current to zero: "
        "s(T) = s held while s(0+) did not. A period now goes on in the mode the last one ended "
        "in wherever its stores are consistent with it (`run(..., mode=...)`); the steady state "
        "equals a 1 s transient's last period to 2e-14.",
        coil_bridge_steady(),
        "test_a_coil_conducting_through_the_bridge_at_the_period_boundary_is_not_cut in tests/sim/test_monodromy.py"))
    def coil_current_kept() -> bool:
        text = netlist_of_test("sim/test_monodromy.py", "BRIDGE_WITH_COIL")
        r = rn.simulate(rn.loads_netlist(text + "initial: {generator.coil: 0.5}\n").network, 1e-3)
        return abs(r.initial_jump_energy) < 1e-12
    issues.append((
        "An initial coil current in series with ideal diodes is cut at t = 0",
        "the netlist BRIDGE_WITH_COIL of tests/sim/test_monodromy.py with `initial: {generator.coil: 0.5}`",
        "the current goes on through two diodes of the bridge into the capacitor",
        "the current is zero at 0+ and 1.25e-4 J (L i^2 / 2) is reported as `initial_jump_energy`",
        "the start's impulse balance carried flow impulses (charge, momentum) through across stores "
        "and sources, but not their dual, the across (flux) impulse a coil needs to change its "
        "current, so the impulse-level LCP saw no reason for a diode to close. It now also "
        "computes, for a candidate that makes a flow store jump, the across impulses at the open "
        "switches (`sim/flux_impulse.py`: node flux potentials, zero across every element with a "
        "finite across, C (x+ - x-) across the jumping store, minimum norm), and flips an open "
        "switch that they would forward-bias; where no mode keeps every flow store, the cut stays. "
        "The start's impulse signs are now judged against the charges of the potentials after the "
        "jump as well, C |e+|, which the pivoting reached as rounding. The current then flows on "
        "through d1 and d4 (d2 and d3 for a negative one), with the slope "
        "L di/dt = -(r_i |i| + 2 v_f) sign(i) to 1e-4.", coil_current_kept(),
        "test_an_initial_coil_current_flows_on_through_the_bridge in tests/sim/test_monodromy.py"))
    issues.append((
        "Shooting does not converge for a flywheel 1e4 times heavier than the input",
        "`models/mmr_rig_torque.yaml` with `--set J_g=1000` (c_e <= 1), or `models/quarter_car_mmr.yaml` "
        "with `--set b_2=1e4`",
        "the periodic orbit (the generator turning at nearly the input's peak speed, touched twice a period)",
        "'steady_state: shooting did not converge in 40 iterations (residual 2e-01); try a transient'",
        "the period map contracts the generator's speed by only 1e-4 per period and has a kink "
        "where the input starts to touch it, so Newton (with the exact monodromy as with finite "
        "differences) steps far past the orbit from rest and its backtracking stalls. Where "
        "Newton stalls, a trust-region least-squares iteration (scipy's 'trf') on the same map "
        "and Jacobian now reaches the orbit of both (1.5 s and 2.1 s); nearly unloaded, the "
        "torque rig's flywheel turns at the input's free peak speed, P_e = c_e W^2 to 1e-6. The "
        "quarter car with b_2 = 1e4 and also c_e = 1e-3 (a generator time constant of 1e7 s) is "
        "still refused, with the message 'shooting did not converge ... try a transient'.",
        steady_runs("mmr_rig_torque.yaml", J_g=1000.0), "test_a_heavy_flywheel_reaches_its_orbit in tests/symbolic/test_numeric_code.py"))
    def series_coils_share_flux() -> bool:
        text = ("regshock: 1\nname: series-coils\nelements:\n"
                "  - {name: l1, type: inductor, nodes: [a, b], L: 1}\n"
                "  - {name: l2, type: inductor, nodes: [b, ground], L: 3}\n"
                "  - {name: r, type: resistor, nodes: [a, ground], R: 1}\n"
                "initial: {l1: 1, l2: 3}\n")
        r = rn.simulate(rn.loads_netlist(text).network, 1e-9)
        return abs(r.initial_jump_energy + 1.5) < 1e-12
    issues.append((
        "Coils in series given different currents gain energy at t = 0",
        "inductors l1 [a, b] (1 H) and l2 [b, ground] (3 H), a resistor [a, ground], `initial: {l1: 1, l2: 3}` "
        "(found by a scan of day-one circuits; the mechanical dual, springs in series, alike)",
        "the loop's flux linkage kept: i+ = (L1 i1 + L2 i2) / (L1 + L2) = 2.5 A, `initial_jump_energy` -1.5 J",
        "i+ = 3 A (l2's current kept, l1's overwritten) and `initial_jump_energy` +4.0 J",
        "the jump at a start balanced flow impulses (charge, momentum) only; a flow store that the "
        "mode makes dependent simply took the value of the store it depends on. The start now also "
        "balances across impulses (`sim/flux_balance.py`: node flux potentials, zero across every "
        "element with a finite across, C (x+ - x-) across each flow store, and the mode's cut-sets "
        "after the jump), the dual of the charge two capacitors in parallel share.",
        series_coils_share_flux(),
        "test_coils_in_series_with_different_currents_keep_their_flux_linkage in tests/sim/test_dependent_stores.py"))
    def table_stop_coasts() -> bool:
        text = netlist_of_test("sim/test_switching.py", "TABLE_RIG")
        r = rn.simulate(rn.loads_netlist(text.replace("VALUES", "[0, 0.01, 0.01, 0.01]")).network, 2.0)
        w = 0.02 * 2 * math.pi / 0.025
        return abs(r.mean_power("load") * 2.0 / (10 * w * w * 0.5 + 0.005 * w * w) - 1) < 1e-12
    issues.append((
        "A clutch whose table input stops is dragged to a stop with it",
        "the rig of docs/design.md section 7 driven by a displacement table that stops at t = 0.5 s "
        "(TABLE_RIG in tests/sim/test_switching.py); also a reversal there, and the quarter car on a "
        "21-sample table road (found by a scan)",
        "the sprag overruns and the flywheel coasts: E_load = c w^2 0.5 s + J w^2 / 2 = 126.45727 J",
        "the flywheel stopped dead with the input (126.33094 J, an energy-balance residual of 1e-3); the "
        "reversal and the table road: 'no consistent state of switches ... at t = 0.5 s'",
        "at a table breakpoint the stores were made consistent in the mode the run was in. A "
        "breakpoint is now a jump like a start (`SwitchingLogic.start` at t, from the stores and "
        "node positions), and the energy of such jumps is set apart in the balance "
        "(`Trajectory.breakpoint_jumps`).",
        table_stop_coasts(),
        "test_a_clutch_whose_table_input_stops_overruns_and_the_flywheel_coasts in tests/sim/test_switching.py"))

    def screw_jump_kept() -> bool:
        text = netlist_of_test("sim/test_dependent_stores.py", "SCREW_JUMP")
        r = rn.simulate(rn.loads_netlist(text, {"lead": "1e-5"}).network, 0.01)
        v = float(r.series(["body"], [0.0])["body"][0])
        return abs(v / (130 / 370) - 1) < 1e-12
    issues.append((
        "A velocity step through a fine lead screw loses the flywheel",
        "a 1 m/s road step through an inerter (60 kg) and a lead screw of 10 um lead (6e5 rad/m) to a "
        "flywheel of 70 (l / 2 pi)^2 kg m^2 (70 kg reflected; SCREW_JUMP in tests/sim/test_dependent_stores.py)",
        "momentum shared: v_body(0+) = 130/370 m/s at every lead",
        "v_body(0+) = 0.99999973 (the flywheel's 1.8e-10 kg m^2 dropped), 120 J instead of 42.16 J; "
        "the quarter car's P_e 4e-4 off at `--set lead=1e-5`",
        "the impulse balance's pseudo-inverse cut singular values below eps |A|, and element values 1e16 "
        "apart put the flywheel's there. It is now equilibrated by powers of two, with two refinement "
        "steps (every component to rounding). At a 1 um lead (ratio 6e6) the mode reduction still "
        "loses the primary inerter's across; realistic leads (>= 1 mm) are far from it.",
        screw_jump_kept(),
        "test_a_velocity_step_through_a_lead_screw_shares_momentum_at_any_lead in tests/sim/test_dependent_stores.py"))

    def rc_follows_source() -> bool:
        text = netlist_of_test("sim/test_linear_engine.py", "RC_MAINS")
        r = rn.steady_state(rn.loads_netlist(text, {"C": "1e-10"}).network)
        w = 2 * math.pi * 50
        exact = (325 * w * 1e-10) ** 2 / (2 * (1 + (w * 1e-10) ** 2))
        return abs(r.mean_power("r1") / exact - 1) < 1e-12
    issues.append((
        "A resistor's power is lost to cancellation beside a capacitor that follows its source",
        "1 ohm in series with C on 325 V / 50 Hz (RC_MAINS in tests/sim/test_linear_engine.py), C from "
        "100 nF down to 100 pF (found by a scan)",
        "P_R = (A w C)^2 R / 2 (1 + (w R C)^2)",
        "4e-8 off at 100 nF, 2e-5 at 10 nF, 26 % at 100 pF (the energy balance did not show it)",
        "the window's quadratic forms were taken over the states, where the current is the small "
        "difference of two large voltages, and a stiff pole (1/RC up to 1e10 1/s) kept the sine in "
        "the exponential (the resonance test used |B| for every mode). The forms are now taken in the "
        "split's coordinates (the difference is formed once, in the row), and the resonance bound is "
        "per mode. The source's and the capacitor's real powers, second order in w R C, stay known only "
        "to eps / (w R C)^2 of their reactive power.",
        rc_follows_source(),
        "test_a_capacitor_that_follows_its_source_dissipates_the_closed_form in tests/sim/test_linear_engine.py"))

    def scaled_orbit() -> bool:
        body = netlist_of_test("sim/test_steady_speed.py", "SCALED")
        bridge = ("  - {name: bridge, type: bridge_rectifier, nodes: [q, ground, dc, m], v_f: 0.7*sb, r_on: 0.05*b}\n"
                  "  - {name: rm, type: resistor, nodes: [m, ground], R: 0.1*b}")
        net = body.replace("BRIDGE", bridge)
        ref = rn.steady_state(rn.loads_netlist(net).network).mean_power("load")
        got = rn.steady_state(rn.loads_netlist(net, {"b": "1e-12"}).network).mean_power("load")
        return abs(got / ref - 1) < 1e-12
    issues.append((
        "The steady state of a network with stores of very different sizes is off",
        "a sine source, R-L, a diode bridge and R||C written with an impedance scale b (SCALED in "
        "tests/sim/test_steady_speed.py): R -> b R, L -> b L, C -> C / b, volts by sqrt(b) (found by a scan)",
        "every mean power independent of b (the same equations in other units)",
        "at b = 1e-12 an orbit 3.6 % off at a residual of 5e-14; without the bridge, 'no periodic orbit' "
        "at b = 1e-12, 1e6, 1e12",
        "shooting's norms and steps mixed a 5e7 A coil current with a 1e-5 V capacitor voltage. Every "
        "store is now weighed by sqrt(|C|) (sqrt(2 x energy) units) in the norms, the Newton and "
        "trust-region steps and the linear solve.",
        scaled_orbit(),
        "test_the_orbit_does_not_depend_on_the_units_of_the_stores in tests/sim/test_steady_speed.py"))
    for title, inp, expected, got, cause, fixed, test in issues:
        status = f"**fixed**; covered by {test}" if fixed else f"**open**; pinned (xfail strict) by {test}"
        when = "Got (before the fix)" if fixed else "Got"
        P(f"- **{title}.** Input: {inp}. Expected: {expected}. {when}: {got}. Cause: {cause} Status: {status}.")
    P("")

    # --- benchmark --------------------------------------------------------------------------------------
    if not args.no_benchmark:
        P("## Benchmark: torque-source MMR, 10 s from rest")
        P("")
        P("`python benchmarks/bench_mmr_torque.py` (one run in a fresh process; regshock_net's")
        P("time includes building the model, i.e. the symbolic reduction of each mode, but not importing")
        P("the package; times depend on the machine; warm, with the modes reduced, see")
        P("`benchmarks/run_all.py`):")
        P("")
        out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_mmr_torque.py")],
                             capture_output=True, text=True, check=True).stdout   # a fresh process
        P(out.rstrip())
        P("")
    print("\n".join(L))


if __name__ == "__main__":
    main()
