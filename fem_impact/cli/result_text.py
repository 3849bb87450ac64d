"""Plain-text summary of a run for the terminal."""

from __future__ import annotations


def _vec(v):
    return "[" + ", ".join(f"{x:+.5g}" for x in v) + "]"


def format_result(result) -> str:
    d = result.to_dict()
    lines = [
        f"scene {d['scene']}: e = {d['e']:.6f} (rigid-body-equivalent velocities)",
        f"  e from reference velocities = {d['e_reference_velocities']:.6f}"
        if d["e_reference_velocities"] is not None else "  e from reference velocities: n/a",
        f"  contact: {d['impacts']} interval(s), duration {d['contact_duration_s'] * 1e3:.5g} ms, "
        f"peak force {d['peak_force_N']:.6g} N, peak indentation {d['peak_indentation_m'] * 1e6:.5g} µm",
        f"  energy error {d['energy_error']:.2e} (relative, over the run)",
        f"  effects simulated: {', '.join(d['effects']) or 'none beyond the linear modal model'}",
    ]
    if d["effects_omitted"]:
        lines.append(f"  effects switched off: {', '.join(d['effects_omitted'])}")
    for name, modes in d["modes"].items():
        lines.append(f"  {name}: " + "; ".join(
            f"{m['count']} {m['source']} {m['family']} modes, ω {m['frequencies_rad_s'][0]:.4g}"
            f"..{m['frequencies_rad_s'][-1]:.4g} rad/s" for m in modes))
    lines.append("  body            velocity before [vx, vy, ω]      rigid-equivalent after          reference after")
    for name, b in d["bodies"].items():
        lines.append(f"  {name:<15} {_vec(b['velocity_before']):<32} {_vec(b['velocity_after']):<31} "
                     f"{_vec(b['reference_velocity_after'])}")
    drift = {n: b["frame_drift_rad"] for n, b in d["bodies"].items() if b["frame_drift_rad"] > 1e-4}
    for name, value in drift.items():
        lines.append(f"  note: {name}'s modal coordinates carry up to {value:.2g} rad of rigid rotation "
                     f"(clamped frame); linear modal kinematics err by O(δ²) ≈ {value**2:.1g} there")
    e = d["energy"]
    lines.append(f"  energy (J): initial {e['initial_total']:.6g} -> rigid kinetic {e['rigid_kinetic']:.6g}, "
                 f"vibration kinetic {e['vibration_kinetic']:.6g}, strain {e['strain']:.6g}, "
                 f"contact {e['contact']:.3g}, dissipated {e['dissipated']:.3g}"
                 + "".join(f", {label} {e[key]:.6g}" for key, label in
                           (("plastic_work", "plastic work"), ("viscous", "viscous")) if e.get(key)))
    s = d["solver"]
    work = (f"{s['rhs_evaluations']} evaluations" if s["rhs_evaluations"]
            else ("compiled" if s.get("compiled") else "interpreted"))
    lines.append(f"  solver {s['method']} rtol {s['rtol']:g}: {s['steps']} steps, {work}, "
                 f"ended: {s['end_reason']} at "
                 f"{s['end_time_s'] * 1e3:.4g} ms; wall time {d['wall_time_s']:.3g} s")
    ledger = d["energy_ledger"]
    if ledger:
        shares = ", ".join(f"{k.replace('_', ' ')} {100 * v:.3g} %" for k, v in ledger["share_of_loss"].items()
                           if v != 0.0)
        lines.append(f"  loss of rigid-body energy (1 − e²): {shares or 'none'}; "
                     f"balance error {ledger['balance_error']:.2g} J")
    for warning in d["warnings"]:
        lines.append(f"  warning: {warning}")
    return "\n".join(lines)
