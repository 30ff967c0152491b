"""campaign_controller.py: a campaign's external controller written in Python.

An ``attitude campaign`` whose ``[controller]`` is ``command = "..."`` starts this
script once per run. The run's plant is served on a plant service of its own; the
script finds it in its environment (``ATTITUDE_SERVICE``, ``ATTITUDE_IOX2_PREFIX``,
``ATTITUDE_PLANT``, ``ATTITUDE_MODEL``, ``ATTITUDE_STEP``, ``ATTITUDE_STOP``),
attaches to it and steps it from t = 0 to the stop time by the campaign's step, then
exits 0. Anything else (an exception, a wrong step, exiting early) fails the run
with a sentence that ends with the last lines this script wrote to stderr.

The law is the catalog's quaternion-feedback PD controller, run in this process as
an ``attitude.Plant`` (a controller is a model without states): at each point its
inputs are the plant outputs of the same names and its outputs the plant inputs of
the same names. Each ``--parameter NAME=VALUE`` sets one of its parameters (the
gains, the nominal inertia it scales them with); ``campaigns/external_python.toml``
passes the campaign's nominal inertia as ``{nominal:J_xx}`` and so on. Put your own
law in ``command()``: anything that maps the measured outputs to the inputs.

    attitude campaign campaigns/external_python.toml --out external_python
"""

import argparse
import os
import sys

import attitude


def parameter(text):
    """NAME=VALUE, the value a float."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name, float(value)


def command(law, measured):
    """The law's outputs, by name, for the plant outputs ``measured`` (by name)."""
    law.set(**{name: measured[name] for name in law.input_names})
    return dict(zip(law.output_names, law.outputs))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--controller", default="AttitudePdController", help="a catalog controller")
    ap.add_argument("--parameter", type=parameter, action="append", default=[], metavar="NAME=VALUE")
    args = ap.parse_args()

    env = os.environ
    client = attitude.PlantClient(env["ATTITUDE_SERVICE"], prefix=env["ATTITUDE_IOX2_PREFIX"], wait="hybrid")
    plant = client.attach(int(env["ATTITUDE_PLANT"]), env["ATTITUDE_MODEL"])
    # The campaign's step and stop time, exactly: they are written so they read back as the same float.
    h, stop = float(env["ATTITUDE_STEP"]), float(env["ATTITUDE_STOP"])
    law = attitude.Plant(args.controller, **dict(args.parameter))
    undriven = [name for name in plant.input_names if name not in law.output_names]
    if undriven:
        sys.exit(f"{args.controller} does not command the plant inputs {', '.join(undriven)}")
    measured_names = plant.state_names + plant.output_names
    for _ in range(round(stop / h)):
        torque = command(law, dict(zip(measured_names, plant.all_outputs)))
        plant.step([torque[name] for name in plant.input_names], h)
    print(f"stepped to t = {plant.time} s", file=sys.stderr)


if __name__ == "__main__":
    main()
