"""zenoh_detumble.py: a Python controller on a plant server on another host, over Zenoh.

Rate damping (M = -k J omega, per body axis) detumbles a rigid spacecraft on the
server, reached through its --zenoh-listen locator with attitude.remote; the same
loop runs beside it on an attitude.Plant in this process, and every step of the two
is compared bit for bit. The password is read from $ATTITUDE_ZENOH_PASSWORD (never
from the command line, where other users could read it). It prints, as its last line,
    final rate: W rad/s, steps: N, equal to in process: yes, rtt p50: A us, p99: B us

    ATTITUDE_ZENOH_PASSWORD=... python zenoh_detumble.py --connect tcp/host-a:7447 --user alice
"""

import argparse
import math
import os
import sys
import time

import numpy as np

import attitude
from attitude.remote import RemotePlantClient


def torque(plant, inertia, gain):
    """M = -gain J omega on each body axis (``inertia``: the diagonal of the tensor)."""
    names = plant.state_names
    return [-gain * j * plant.state[names.index(f"omega_{a}")] for a, j in zip("xyz", inertia)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--connect", required=True, help="the server's --zenoh-listen locator (tcp/HOST:PORT, tls/HOST:PORT)")
    ap.add_argument("--service", default="attitude/plant")
    ap.add_argument("--user", default=None, help="a user of the server's --zenoh-credentials")
    ap.add_argument("--tls-root-ca", default=None, help="for tls/: the PEM file of the authority of the server's certificate")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    ap.add_argument("--step", type=float, default=0.01, help="communication step [s]")
    ap.add_argument("--gain", type=float, default=0.5, help="rate-damping gain k [1/s]")
    args = ap.parse_args()
    if not (args.step > 0 and args.duration >= 0):
        sys.exit("zenoh_detumble: --step must be positive and --duration not negative.")

    tumbling = dict(omega_x=0.3, omega_y=-0.2, omega_z=0.1)
    try:
        client = RemotePlantClient(
            args.service,
            connect=args.connect,
            user=args.user,
            password=os.environ.get("ATTITUDE_ZENOH_PASSWORD"),
            tls_root_ca=args.tls_root_ca,
        )
        plant = client.create("RigidSpacecraft", **tumbling)
    except (ConnectionError, attitude.PlantServerError, ValueError) as e:
        sys.exit(f"zenoh_detumble: {e}")
    twin = attitude.Plant("RigidSpacecraft", **tumbling)
    inertia = [plant.start_values[f"J_{a}{a}"] for a in "xyz"]

    steps = round(args.duration / args.step)
    equal = True
    rtt = []
    for _ in range(steps):
        u = torque(plant, inertia, args.gain)
        t0 = time.perf_counter_ns()
        try:
            plant.step(u, args.step)
        except attitude.PlantServerError as e:
            sys.exit(f"zenoh_detumble: the step failed: {e}")
        rtt.append(time.perf_counter_ns() - t0)
        twin.step(torque(twin, inertia, args.gain), args.step)
        equal = equal and bool(np.all(plant.all_outputs.view(np.uint64) == twin.all_outputs.view(np.uint64)))
    rate = math.sqrt(sum(plant.state[plant.state_names.index(f"omega_{a}")] ** 2 for a in "xyz"))
    plant.destroy()
    client.close()

    line = f"final rate: {rate:.3e} rad/s, steps: {steps}, equal to in process: {'yes' if equal else 'no'}"
    if rtt:
        rtt.sort()
        at = lambda q: rtt[max(0, math.ceil(q * len(rtt)) - 1)] / 1e3
        line += f", rtt p50: {at(0.5):.2f} us, p99: {at(0.99):.2f} us"
    print(line)
    sys.exit(0 if equal else 1)


if __name__ == "__main__":
    main()
