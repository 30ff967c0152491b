"""example_controller.py: a Python controller loop on the plant server, plotted.

The catalog's quaternion-feedback PD law (AttitudePdController: M = -J (Kp sign(e4) e
+ Kd omega), Kp = 2 wn^2, Kd = 2 zeta wn) slews a rigid spacecraft on the plant
server from 3-1-3 Euler angles (40, 60, 30) deg at rest to the reference attitude.
The law runs in this process as an attitude.Plant of the controller model; the
loop closes by variable names (each controller input is the plant output of the
same name, each controller output the plant input of the same name). It plots the
attitude error and the torques into --plot (PNG) and prints, as its last line,
    final attitude error: E rad, steps: N, rtt p50: A us, p99: B us

    python example_controller.py --service attitude/plant --duration 20 --plot slew.png
"""

import argparse
import math
import sys
import time

import numpy as np

import attitude


def start_quaternion(psi, theta, phi):
    """The quaternion (q1, q2, q3, q4) of 3-1-3 Euler angles [rad]."""
    return [
        math.sin(theta / 2) * math.cos((psi - phi) / 2),
        math.sin(theta / 2) * math.sin((psi - phi) / 2),
        math.cos(theta / 2) * math.sin((psi + phi) / 2),
        math.cos(theta / 2) * math.cos((psi + phi) / 2),
    ]


def attitude_error(plant):
    """The principal angle [rad] between the body and the reference attitude."""
    q = [plant.state[plant.state_names.index(n)] for n in ("q1", "q2", "q3", "q4")]
    return 2 * math.atan2(math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2), abs(q[3]))


def plot(path, model, times, errors, torques):
    """The attitude error and the torques against time, into a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
    ax1.semilogy(times, [max(e, 1e-12) for e in errors])
    ax1.set_ylabel("attitude error [rad]")
    ax1.set_title(f"PD slew of {model} over the plant server (Python client)")
    for a, name in enumerate(("M_x", "M_y", "M_z")):
        ax2.plot(times[1:], [m[a] for m in torques], label=name)
    ax2.set_ylabel("torque [N m]")
    ax2.set_xlabel("time [s]")
    ax2.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=80)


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

    q0 = start_quaternion(*(math.radians(a) for a in (40.0, 60.0, 30.0)))
    start = dict(omega_x=0.0, omega_y=0.0, omega_z=0.0, q1=q0[0], q2=q0[1], q3=q0[2], q4=q0[3])
    try:
        client = attitude.PlantClient(args.service, prefix=args.prefix)
        plant = client.create(args.model, **start)
        inertia = {n: v for n, v in plant.start_values.items() if n.startswith("J_")}
        law = attitude.Plant("AttitudePdController", omega_n=args.wn, zeta=args.zeta, **inertia)
    except (ConnectionError, attitude.PlantServerError, ValueError, KeyError) as e:
        sys.exit(f"example_controller: {e}")
    # Close the loop by names: the law's inputs are plant outputs, its outputs plant inputs.
    names = plant.state_names + plant.output_names
    measured_at = [names.index(n) for n in law.input_names]
    torque_at = [plant.input_names.index(n) for n in law.output_names]

    u = np.zeros(len(plant.input_names))
    steps = round(args.duration / args.step)
    times, errors, torques, rtt = [0.0], [attitude_error(plant)], [], []
    for _ in range(steps):
        law.step(plant.all_outputs[measured_at], args.step)
        u[torque_at] = law.outputs
        torques.append(u[torque_at].copy())
        t0 = time.perf_counter_ns()
        try:
            plant.step(u, args.step)
        except attitude.PlantServerError as e:
            sys.exit(f"example_controller: the step failed: {e}")
        rtt.append(time.perf_counter_ns() - t0)
        times.append(plant.time)
        errors.append(attitude_error(plant))
    plant.destroy()

    if args.plot:
        plot(args.plot, args.model, times, errors, torques)
    if rtt:
        rtt.sort()
        at = lambda q: rtt[max(0, math.ceil(q * len(rtt)) - 1)] / 1e3
        print(f"final attitude error: {errors[-1]:.3e} rad, steps: {steps}, rtt p50: {at(0.5):.2f} us, p99: {at(0.99):.2f} us")
    else:
        print(f"final attitude error: {errors[-1]:.3e} rad, steps: 0 (no round trips to time)")


if __name__ == "__main__":
    main()
