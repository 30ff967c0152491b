"""example_controller.py: a Python controller loop on the plant server, plotted.

Quaternion-feedback PD control (M = -Kp J sign(q4) q_vec - Kd J omega, Kp = 2 wn^2,
Kd = 2 zeta wn) slews a rigid spacecraft from 3-1-3 Euler angles (40, 60, 30) deg at
rest to the reference attitude; the controller finds its variables by name in the
plant's layout. It plots the attitude error and the torques into --plot (PNG) and
prints, as its last line,
    final attitude error: E rad, steps: N, rtt p50: A us, p99: B us

    python example_controller.py --service attitude/plant --duration 20 --plot slew.png
"""

import argparse
import math
import sys
import time

import attitude_plant


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--service", default="attitude/plant")
    ap.add_argument("--prefix", default=None, help="iceoryx2 prefix (default: the user's own session)")
    ap.add_argument("--model", default="RigidSpacecraft")
    ap.add_argument("--duration", type=float, default=20.0, help="simulated time [s]")
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s]")
    ap.add_argument("--wn", type=float, default=0.6, help="closed-loop natural frequency [rad/s]")
    ap.add_argument("--zeta", type=float, default=0.9, help="closed-loop damping ratio")
    ap.add_argument("--plot", default=None, help="write the plot to this PNG file")
    args = ap.parse_args()
    if not (args.step > 0 and args.duration >= 0):
        sys.exit("example_controller: --step must be positive and --duration not negative.")

    psi, theta, phi = (math.radians(a) for a in (40.0, 60.0, 30.0))
    q0 = [math.sin(theta / 2) * math.cos((psi - phi) / 2), math.sin(theta / 2) * math.sin((psi - phi) / 2),
          math.cos(theta / 2) * math.sin((psi + phi) / 2), math.cos(theta / 2) * math.cos((psi + phi) / 2)]
    start = {"omega_x": 0.0, "omega_y": 0.0, "omega_z": 0.0, "q1": q0[0], "q2": q0[1], "q3": q0[2], "q4": q0[3]}
    try:
        client = attitude_plant.PlantClient.connect(args.service, prefix=args.prefix)
        plant = client.create(args.model, start)
    except attitude_plant.PlantError as e:
        sys.exit(f"example_controller: {e.message}")
    w_at = [plant.output_index(n) for n in ("omega_x", "omega_y", "omega_z")]
    q_at = [plant.output_index(n) for n in ("q1", "q2", "q3", "q4")]
    m_at = [plant.input_index(n) for n in ("M_x", "M_y", "M_z")]
    p = plant.parameter
    J = [[p("J_xx"), p("J_xy"), p("J_xz")], [p("J_xy"), p("J_yy"), p("J_yz")], [p("J_xz"), p("J_yz"), p("J_zz")]]
    kp, kd = 2 * args.wn ** 2, 2 * args.zeta * args.wn

    u = [0.0] * plant.n_inputs
    y = plant.outputs
    steps = round(args.duration / args.step)
    times, errors, torques, rtt = [0.0], [], [], []

    def error_of(y):
        qv = math.sqrt(sum(y[i] ** 2 for i in q_at[:3]))
        return 2 * math.atan2(qv, abs(y[q_at[3]]))

    errors.append(error_of(y))
    for _ in range(steps):
        sign = -1.0 if y[q_at[3]] < 0 else 1.0
        for a in range(3):
            jq = sum(J[a][b] * y[q_at[b]] for b in range(3))
            jw = sum(J[a][b] * y[w_at[b]] for b in range(3))
            u[m_at[a]] = -kp * sign * jq - kd * jw
        torques.append([u[i] for i in m_at])
        t0 = time.perf_counter_ns()
        try:
            y = plant.step(u, args.step)
        except attitude_plant.PlantError as e:
            sys.exit(f"example_controller: the step failed: {e.message}")
        rtt.append(time.perf_counter_ns() - t0)
        times.append(plant.time_s)
        errors.append(error_of(y))
    plant.destroy()

    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
        ax1.semilogy(times, [max(e, 1e-12) for e in errors])
        ax1.set_ylabel("attitude error [rad]")
        ax1.set_title(f"PD slew of {args.model} over the plant server (Python client)")
        for a, name in enumerate(("M_x", "M_y", "M_z")):
            ax2.plot(times[1:], [m[a] for m in torques], label=name)
        ax2.set_ylabel("torque [N m]")
        ax2.set_xlabel("time [s]")
        ax2.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=80)

    if rtt:
        rtt.sort()
        at = lambda q: rtt[max(0, math.ceil(q * len(rtt)) - 1)] / 1e3
        print(f"final attitude error: {errors[-1]:.3e} rad, steps: {steps}, rtt p50: {at(0.5):.2f} us, p99: {at(0.99):.2f} us")
    else:
        print(f"final attitude error: {errors[-1]:.3e} rad, steps: 0 (no round trips to time)")


if __name__ == "__main__":
    main()
