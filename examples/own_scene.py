"""A scene of one's own: load `own_scene.toml`, run it, and check it the way a rigid-body
model would use it.

    python examples/own_scene.py          # or: fem-impact run examples/own_scene.toml

The ball and the free rod conserve momentum, and the kinetic energy the rigid model loses,
½ (1 − e²) m̂ v⁻² (paper Eq. 19, docs/model.md §3), is the energy left in the rod's
vibration (kinetic + strain) after the impact.
"""

from pathlib import Path

import fem_impact

SCENE = Path(__file__).with_name("own_scene.toml")


def main(modes=None, show=True) -> dict:
    """Run the scene (with `modes` free–free modes instead of the file's 40 if given) and
    return e, the post-impact velocities (m/s), momenta (kg·m/s) and energies (J)."""
    overrides = [] if modes is None else [f"bodies.rod.modes.count={modes}"]
    scene = fem_impact.load_scene(SCENE, overrides)
    result = fem_impact.simulate(scene)
    d = result.to_dict()
    ball, rod = scene.bodies["ball"], scene.bodies["rod"]
    m_ball, m_rod = ball.mass, rod.density * rod.area * rod.length
    v_ball = d["bodies"]["ball"]["velocity_after"][0]
    v_rod = d["bodies"]["rod"]["velocity_after"][0]
    v0 = ball.velocity[0]
    m_hat = m_ball * m_rod / (m_ball + m_rod)            # Eq. 13 for two point masses
    out = {
        "e": d["e"],
        "ball_velocity_before": v0, "ball_velocity_after": v_ball, "rod_velocity_after": v_rod,
        "momentum_before": m_ball * v0, "momentum_after": m_ball * v_ball + m_rod * v_rod,
        "rigid_energy_loss_J": 0.5 * (1.0 - d["e"] ** 2) * m_hat * v0**2,
        "vibration_energy_J": d["energy"]["vibration_kinetic"] + d["energy"]["strain"],
        "contact_duration_s": d["contact_duration_s"],
        "impacts": d["impacts"],
    }
    if show:
        print(f"{scene.description}\n  e = {out['e']:.6f}; after the impact: ball "
              f"{v_ball:+.5f} m/s, rod {v_rod:+.5f} m/s (rigid-body-equivalent)")
        print(f"  momentum {out['momentum_before']:.6g} -> {out['momentum_after']:.6g} kg·m/s; "
              f"rigid model loses {out['rigid_energy_loss_J']:.6g} J, the rod vibrates with "
              f"{out['vibration_energy_J']:.6g} J")
    return out


if __name__ == "__main__":
    main()
