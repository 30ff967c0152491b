// A closed attitude loop in C++ through Model Exchange: the importer (this program)
// integrates the plant's continuous states with its own classical Runge-Kutta 4
// (1 ms steps), asking the FMU only for derivatives, while the controller FMU runs
// as Co-Simulation; once through FMI 2.0 and once through FMI 3.0, both loaded with
// dlopen from the one library.
//
// At 30 s it saves the plant's and the controller's FMU states in memory, runs on
// to the end, restores both and runs the second half again: the ends must be
// equal bit for bit. The loop must bring the attitude to the reference.
//
// usage: me_loop LIB PLANT_GUID CONTROLLER_GUID STEPS N PLANT_MEASURED_VR x7
//            PLANT_COMMAND_VR xN CTRL_INPUT_VR x7 CTRL_OUTPUT_VR xN
// (7 measured signals, the body rates and the quaternion, which must be the plant's
// first seven states; N <= 4 commands.)
// prints: key=value pairs per standard; exit 0 when every check passed.

#include <dlfcn.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Vrs = std::vector<uint32_t>;

class Library {
  public:
    explicit Library(const char *path) : handle_(dlopen(path, RTLD_NOW | RTLD_LOCAL)) {
        if (!handle_) throw std::runtime_error(std::string("dlopen: ") + dlerror());
    }
    ~Library() { dlclose(handle_); }
    Library(const Library &) = delete;
    Library &operator=(const Library &) = delete;
    template <typename F> F get(const char *name) const {
        void *f = dlsym(handle_, name);
        if (!f) throw std::runtime_error(std::string("missing symbol ") + name);
        return reinterpret_cast<F>(f);
    }

  private:
    void *handle_;
};

void check(int status, const char *what) {
    if (status != 0) throw std::runtime_error(std::string(what) + " returned " + std::to_string(status));
}

// What the loop needs of an instance, whatever the standard.
class Instance {
  public:
    virtual ~Instance() = default;
    virtual void get(const Vrs &vr, double *v) = 0;
    virtual void set(const Vrs &vr, const double *v) = 0;
    virtual void do_step(double t, double h) = 0;  // Co-Simulation
    virtual void derivatives(double t, const double *x, double *dx, size_t n) = 0;  // Model Exchange
    virtual void completed() = 0;
    virtual void *save() = 0;
    virtual void restore(void *state) = 0;
};

struct Callbacks2 {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *allocate, *release, *finished, *env;
};

class Fmi2 : public Instance {
  public:
    Fmi2(const Library &lib, const char *guid, bool model_exchange) : lib_(lib) {
        static Callbacks2 none{};
        using Inst = void *(*)(const char *, int, const char *, const char *, const Callbacks2 *, int, int);
        c_ = lib.get<Inst>("fmi2Instantiate")(model_exchange ? "me" : "cs", model_exchange ? 0 : 1, guid, nullptr, &none, 0, 0);
        if (!c_) throw std::runtime_error("fmi2Instantiate failed");
        check(lib.get<int (*)(void *, int, double, double, int, double)>("fmi2SetupExperiment")(c_, 1, 1e-10, 0.0, 0, 0.0), "setup");
        check(call("fmi2EnterInitializationMode"), "enter");
        check(call("fmi2ExitInitializationMode"), "exit");
        if (model_exchange) check(call("fmi2EnterContinuousTimeMode"), "continuous-time mode");
    }
    ~Fmi2() override { lib_.get<void (*)(void *)>("fmi2FreeInstance")(c_); }
    void get(const Vrs &vr, double *v) override {
        check(lib_.get<int (*)(void *, const uint32_t *, size_t, double *)>("fmi2GetReal")(c_, vr.data(), vr.size(), v), "fmi2GetReal");
    }
    void set(const Vrs &vr, const double *v) override {
        check(lib_.get<int (*)(void *, const uint32_t *, size_t, const double *)>("fmi2SetReal")(c_, vr.data(), vr.size(), v), "fmi2SetReal");
    }
    void do_step(double t, double h) override {
        check(lib_.get<int (*)(void *, double, double, int)>("fmi2DoStep")(c_, t, h, 1), "fmi2DoStep");
    }
    void derivatives(double t, const double *x, double *dx, size_t n) override {
        check(lib_.get<int (*)(void *, double)>("fmi2SetTime")(c_, t), "fmi2SetTime");
        check(lib_.get<int (*)(void *, const double *, size_t)>("fmi2SetContinuousStates")(c_, x, n), "fmi2SetContinuousStates");
        check(lib_.get<int (*)(void *, double *, size_t)>("fmi2GetDerivatives")(c_, dx, n), "fmi2GetDerivatives");
    }
    void completed() override {
        int enter = 0, terminate = 0;
        check(lib_.get<int (*)(void *, int, int *, int *)>("fmi2CompletedIntegratorStep")(c_, 1, &enter, &terminate), "completed");
    }
    void *save() override {
        void *s = nullptr;
        check(lib_.get<int (*)(void *, void **)>("fmi2GetFMUstate")(c_, &s), "fmi2GetFMUstate");
        return s;
    }
    void restore(void *s) override {
        check(lib_.get<int (*)(void *, void *)>("fmi2SetFMUstate")(c_, s), "fmi2SetFMUstate");
        check(lib_.get<int (*)(void *, void **)>("fmi2FreeFMUstate")(c_, &s), "fmi2FreeFMUstate");
    }

  private:
    int call(const char *name) { return lib_.get<int (*)(void *)>(name)(c_); }
    const Library &lib_;
    void *c_;
};

class Fmi3 : public Instance {
  public:
    Fmi3(const Library &lib, const char *guid, bool model_exchange) : lib_(lib) {
        if (model_exchange) {
            using Inst = void *(*)(const char *, const char *, const char *, bool, bool, void *, void *);
            c_ = lib.get<Inst>("fmi3InstantiateModelExchange")("me", guid, nullptr, false, false, nullptr, nullptr);
        } else {
            using Inst = void *(*)(const char *, const char *, const char *, bool, bool, bool, bool, const uint32_t *, size_t, void *, void *, void *);
            c_ = lib.get<Inst>("fmi3InstantiateCoSimulation")("cs", guid, nullptr, false, false, false, false, nullptr, 0, nullptr, nullptr, nullptr);
        }
        if (!c_) throw std::runtime_error("fmi3 instantiation failed");
        check(lib.get<int (*)(void *, bool, double, double, bool, double)>("fmi3EnterInitializationMode")(c_, true, 1e-10, 0.0, false, 0.0), "enter");
        check(lib.get<int (*)(void *)>("fmi3ExitInitializationMode")(c_), "exit");
        if (model_exchange) check(lib.get<int (*)(void *)>("fmi3EnterContinuousTimeMode")(c_), "continuous-time mode");
    }
    ~Fmi3() override { lib_.get<void (*)(void *)>("fmi3FreeInstance")(c_); }
    void get(const Vrs &vr, double *v) override {
        check(lib_.get<int (*)(void *, const uint32_t *, size_t, double *, size_t)>("fmi3GetFloat64")(c_, vr.data(), vr.size(), v, vr.size()), "fmi3GetFloat64");
    }
    void set(const Vrs &vr, const double *v) override {
        check(lib_.get<int (*)(void *, const uint32_t *, size_t, const double *, size_t)>("fmi3SetFloat64")(c_, vr.data(), vr.size(), v, vr.size()), "fmi3SetFloat64");
    }
    void do_step(double t, double h) override {
        bool event = false, terminate = false, early = false;
        double last = 0.0;
        using Step = int (*)(void *, double, double, bool, bool *, bool *, bool *, double *);
        check(lib_.get<Step>("fmi3DoStep")(c_, t, h, true, &event, &terminate, &early, &last), "fmi3DoStep");
    }
    void derivatives(double t, const double *x, double *dx, size_t n) override {
        check(lib_.get<int (*)(void *, double)>("fmi3SetTime")(c_, t), "fmi3SetTime");
        check(lib_.get<int (*)(void *, const double *, size_t)>("fmi3SetContinuousStates")(c_, x, n), "fmi3SetContinuousStates");
        check(lib_.get<int (*)(void *, double *, size_t)>("fmi3GetContinuousStateDerivatives")(c_, dx, n), "derivatives");
    }
    void completed() override {
        bool enter = false, terminate = false;
        check(lib_.get<int (*)(void *, bool, bool *, bool *)>("fmi3CompletedIntegratorStep")(c_, true, &enter, &terminate), "completed");
    }
    void *save() override {
        void *s = nullptr;
        check(lib_.get<int (*)(void *, void **)>("fmi3GetFMUState")(c_, &s), "fmi3GetFMUState");
        return s;
    }
    void restore(void *s) override {
        check(lib_.get<int (*)(void *, void *)>("fmi3SetFMUState")(c_, s), "fmi3SetFMUState");
        check(lib_.get<int (*)(void *, void **)>("fmi3FreeFMUState")(c_, &s), "fmi3FreeFMUState");
    }

  private:
    const Library &lib_;
    void *c_;
};

struct Signals {
    Vrs plant_states, plant_torque, ctrl_in, ctrl_out;
    Vrs states;  // every continuous state of the plant, in its order
};

constexpr double kH = 0.01;
constexpr int kSubsteps = 10;

// One communication step: the controller from the measured states, then the
// plant's states by RK4 under the torque held over the step.
void step(Instance &plant, Instance &ctrl, const Signals &s, double t) {
    const size_t n = s.states.size();
    std::vector<double> x(n), k1(n), k2(n), k3(n), k4(n), tmp(n), y(7), m(s.ctrl_out.size());
    plant.get(s.states, x.data());
    plant.get(s.plant_states, y.data());
    ctrl.set(s.ctrl_in, y.data());
    ctrl.do_step(t, kH);
    ctrl.get(s.ctrl_out, m.data());
    plant.set(s.plant_torque, m.data());
    const double dt = kH / kSubsteps;
    for (int j = 0; j < kSubsteps; ++j) {
        const double tj = t + j * dt;
        plant.derivatives(tj, x.data(), k1.data(), n);
        for (size_t i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * dt * k1[i];
        plant.derivatives(tj + 0.5 * dt, tmp.data(), k2.data(), n);
        for (size_t i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * dt * k2[i];
        plant.derivatives(tj + 0.5 * dt, tmp.data(), k3.data(), n);
        for (size_t i = 0; i < n; ++i) tmp[i] = x[i] + dt * k3[i];
        plant.derivatives(tj + dt, tmp.data(), k4.data(), n);
        for (size_t i = 0; i < n; ++i) x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        plant.derivatives(tj + dt, x.data(), k1.data(), n);
        plant.completed();
    }
}

std::array<double, 7> run(Instance &plant, Instance &ctrl, const Signals &s, int from, int to) {
    for (int k = from; k < to; ++k) step(plant, ctrl, s, k * kH);
    std::array<double, 7> x{};
    plant.get(s.plant_states, x.data());
    return x;
}

double attitude_error(const std::array<double, 7> &x) {
    const double n = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]);
    const double v = std::sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) / n;
    return 2.0 * std::atan2(v, std::fabs(x[6]) / n);
}

template <typename Standard>
bool loop(const Library &lib, int version, const char *plant_guid, const char *ctrl_guid, int steps, const Signals &s) {
    Standard plant(lib, plant_guid, true), ctrl(lib, ctrl_guid, false);
    run(plant, ctrl, s, 0, steps / 2);
    void *saved_plant = plant.save();
    void *saved_ctrl = ctrl.save();
    const auto end = run(plant, ctrl, s, steps / 2, steps);
    plant.restore(saved_plant);
    ctrl.restore(saved_ctrl);
    const auto again = run(plant, ctrl, s, steps / 2, steps);
    const bool same = std::memcmp(end.data(), again.data(), sizeof end) == 0;
    const double error = attitude_error(end), rate = std::sqrt(end[0] * end[0] + end[1] * end[1] + end[2] * end[2]);
    std::printf("fmi%d_error_rad=%.3e fmi%d_rate_rad_s=%.3e fmi%d_restored_bit_identical=%d ", version, error, version, rate, version, same ? 1 : 0);
    return same && error < 1e-3;
}

Vrs vrs(char **argv, int first, int n) {
    Vrs v;
    for (int i = 0; i < n; ++i) v.push_back(static_cast<uint32_t>(std::strtoul(argv[first + i], nullptr, 10)));
    return v;
}

}  // namespace

int main(int argc, char **argv) {
    const int n = argc > 5 ? std::atoi(argv[5]) : 0;
    if (n < 1 || n > 4 || argc < 6 + 14 + 2 * n + 1) {
        std::fprintf(stderr, "usage: %s LIB PLANT_GUID CONTROLLER_GUID STEPS N VR x(14 + 2N) STATE_VR...\n", argv[0]);
        return 2;
    }
    try {
        Library lib(argv[1]);
        const int first_state = 6 + 14 + 2 * n;
        const Signals s{vrs(argv, 6, 7), vrs(argv, 13, n), vrs(argv, 13 + n, 7), vrs(argv, 20 + n, n), vrs(argv, first_state, argc - first_state)};
        const int steps = std::atoi(argv[4]);
        const bool ok2 = loop<Fmi2>(lib, 2, argv[2], argv[3], steps, s);
        const bool ok3 = loop<Fmi3>(lib, 3, argv[2], argv[3], steps, s);
        std::printf("failures=%d\n", (ok2 ? 0 : 1) + (ok3 ? 0 : 1));
        return ok2 && ok3 ? 0 : 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
}
