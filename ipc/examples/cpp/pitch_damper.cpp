// pitch_damper.cpp: a pitch damper closed over a plant server from C++, through
// attitude_plant.hpp (RAII, exceptions). The control input is proportional to the
// pitch rate, u = -K q, with the rate output and the control input found by name in
// the plant's layout. Defaults fit RigidSpacecraft (rate omega_y [rad/s], torque
// M_y [N.m], K = 7500 N.m.s, so the rate decays with a time constant J_yy/K = 1 s);
// for an aircraft, name its pitch-rate output and elevator input and give a gain
// with the sign that damps (--rate, --control, --gain).
//
// It starts the rate at --initial-rate, steps --duration seconds, and prints
//   final pitch rate: Q rad/s from Q0 rad/s after N steps
// Options: --service S --prefix P --model M --rate NAME --control NAME --gain K
//          --initial-rate Q0 --duration S --step S --set NAME=VALUE (repeatable: other
//          initial values, e.g. --set omega_x=0 --set omega_z=0 to leave pitch alone)
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "attitude_plant.hpp"

int main(int argc, char** argv) {
    attitude::Options options;
    std::string model = "RigidSpacecraft", rate = "omega_y", control = "M_y";
    double gain = 7500.0, q0 = 0.2, duration = 10.0, h = 0.01;
    std::vector<std::pair<std::string, double>> overrides;
    for (int i = 1; i + 1 < argc; i += 2) {
        std::string k = argv[i], v = argv[i + 1];
        if (k == "--service") options.service = v;
        else if (k == "--prefix") options.iox2_prefix = v;
        else if (k == "--model") model = v;
        else if (k == "--rate") rate = v;
        else if (k == "--control") control = v;
        else if (k == "--gain") gain = std::stod(v);
        else if (k == "--initial-rate") q0 = std::stod(v);
        else if (k == "--duration") duration = std::stod(v);
        else if (k == "--step") h = std::stod(v);
        else if (k == "--set" && v.find('=') != std::string::npos)
            overrides.emplace_back(v.substr(0, v.find('=')), std::stod(v.substr(v.find('=') + 1)));
        else {
            std::fprintf(stderr, "pitch_damper: unknown option %s.\n", k.c_str());
            return 2;
        }
    }
    try {
        attitude::Client client = attitude::Client::connect(options);
        overrides.emplace_back(rate, q0);
        attitude::Plant plant = client.create(model, overrides);
        int u_at = plant.input_index(control);
        if (u_at < 0) throw attitude::Failure({ATTITUDE_ERROR_ARGUMENT, "The plant has no input named " + control + "."});
        std::vector<double> u(plant.count(ATTITUDE_GROUP_INPUTS), 0.0);
        // Errors as values, for the loop: no exception on the hot path.
        long steps = std::lround(duration / h);
        for (long k = 0; k < steps; ++k) {
            u[u_at] = -gain * plant.output(rate);
            if (attitude::Error e = plant.try_step(u.data(), u.size(), h)) {
                std::fprintf(stderr, "pitch_damper: the step failed: %s\n", e.message.c_str());
                return 1;
            }
        }
        // A snapshot round trip, as a controller that checkpoints would do it.
        attitude::Snapshot s = plant.save();
        plant.restore(s);
        std::printf("final pitch rate: %.3e rad/s from %.3e rad/s after %ld steps\n", plant.output(rate), q0, steps);
    } catch (const attitude::Failure& f) {
        std::fprintf(stderr, "pitch_damper: %s (status %s)\n", f.what(), attitude_status_name(f.error.status));
        return 1;
    }
    return 0;
}
