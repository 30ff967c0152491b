// attitude_plant.hpp: a header-only C++17 wrapper of attitude_plant.h.
//
// RAII: a Client closes its connection, a Plant destroys its plant on the server
// and frees it (a Client must outlive its Plants). Errors come either as
// exceptions (attitude::Failure, from the plain methods) or as values (the try_
// methods return an attitude::Error whose status is 0 on success).
//
//   attitude::Client client = attitude::Client::connect(attitude::Options{});
//   attitude::Plant plant = client.create("RigidSpacecraft");
//   std::vector<double> u(plant.count(ATTITUDE_GROUP_INPUTS));
//   u[plant.input_index("M_y")] = 1.0;
//   plant.step(u, 0.01);
//   double q = plant.output("omega_y");
#ifndef ATTITUDE_PLANT_HPP
#define ATTITUDE_PLANT_HPP

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "attitude_plant.h"

namespace attitude {

/// A status (0 for success) and one sentence.
struct Error {
    int status = 0;
    std::string message;
    explicit operator bool() const { return status != 0; }
    static Error of(const attitude_error& e) { return Error{e.status, e.message}; }
};

/// The exception the throwing methods raise.
class Failure : public std::runtime_error {
public:
    explicit Failure(Error e) : std::runtime_error(e.message), error(std::move(e)) {}
    Error error;
};

inline void check(int status, const attitude_error& e) {
    if (status != 0) throw Failure(Error::of(e));
}

/// How to connect.
struct Options {
    std::string service = "attitude/plant";
    std::string iox2_prefix;  // empty: the user's own session
    double deadline_s = 1.0;
    double connect_timeout_s = 10.0;
    int wait_mode = ATTITUDE_WAIT_BUSY_POLL;
    double spin_s = 20e-6;  // hybrid: spin before blocking
};

/// A saved plant state.
using Snapshot = std::vector<double>;

/// A plant on the server: its layout by name and its latest outputs. A plant this
/// client created is destroyed on the server when the object goes; one it attached
/// to (Client::attach) is left to its creator.
class Plant {
public:
    Plant() = default;
    Plant(attitude_client* client, attitude_plant* plant, bool owned = true)
        : client_(client), plant_(plant), owned_(owned) {}
    Plant(Plant&& o) noexcept : client_(o.client_), plant_(std::exchange(o.plant_, nullptr)), owned_(o.owned_) {}
    Plant& operator=(Plant&& o) noexcept {
        if (this != &o) {
            release();
            client_ = o.client_;
            plant_ = std::exchange(o.plant_, nullptr);
            owned_ = o.owned_;
        }
        return *this;
    }
    Plant(const Plant&) = delete;
    Plant& operator=(const Plant&) = delete;
    ~Plant() { release(); }

    size_t count(int group) const { return attitude_plant_count(plant_, group); }
    int input_index(const std::string& name) const { return attitude_plant_index(plant_, ATTITUDE_GROUP_INPUTS, name.c_str()); }
    int output_index(const std::string& name) const { return attitude_plant_index(plant_, ATTITUDE_GROUP_OUTPUTS, name.c_str()); }
    /// The latest value of state or output `name`; throws if there is none.
    double output(const std::string& name) const {
        int i = output_index(name);
        if (i < 0) throw Failure(Error{ATTITUDE_ERROR_ARGUMENT, "The plant has no output named " + name + "."});
        return attitude_plant_outputs(plant_)[i];
    }
    std::vector<double> outputs() const {
        const double* y = attitude_plant_outputs(plant_);
        return std::vector<double>(y, y + count(ATTITUDE_GROUP_OUTPUTS));
    }
    std::vector<std::string> names() const {
        std::vector<std::string> n;
        for (size_t i = 0; i < count(ATTITUDE_GROUP_ALL); ++i) n.emplace_back(attitude_plant_variable_name(plant_, i));
        return n;
    }
    double time() const { return attitude_plant_time(plant_); }

    Error try_step(const double* inputs, size_t n, double h_s) noexcept {
        attitude_error e{};
        int s = attitude_plant_step(client_, plant_, inputs, n, h_s, &e);
        return s ? Error::of(e) : Error{};
    }
    void step(const std::vector<double>& inputs, double h_s) {
        attitude_error e{};
        check(attitude_plant_step(client_, plant_, inputs.data(), inputs.size(), h_s, &e), e);
    }
    void reset() {
        attitude_error e{};
        check(attitude_plant_reset(client_, plant_, &e), e);
    }
    Snapshot save() {
        Snapshot words(ATTITUDE_MAX_BULK_VALUES);
        size_t n = 0;
        attitude_error e{};
        check(attitude_plant_save(client_, plant_, words.data(), words.size(), &n, &e), e);
        words.resize(n);
        return words;
    }
    void restore(const Snapshot& s) {
        attitude_error e{};
        check(attitude_plant_restore(client_, plant_, s.data(), s.size(), &e), e);
    }
    attitude_plant* raw() const { return plant_; }

private:
    void release() noexcept {
        if (plant_) {
            if (owned_) attitude_plant_destroy(client_, plant_, nullptr);
            attitude_plant_free(plant_);
            plant_ = nullptr;
        }
    }
    attitude_client* client_ = nullptr;
    attitude_plant* plant_ = nullptr;
    bool owned_ = true;
};

/// A connection to a plant server.
class Client {
public:
    /// Connects; errors as a value (`out` is set on success).
    static Error try_connect(const Options& o, Client& out) noexcept {
        attitude_client_options c;
        attitude_client_options_default(&c);
        c.service = o.service.c_str();
        c.iox2_prefix = o.iox2_prefix.empty() ? nullptr : o.iox2_prefix.c_str();
        c.deadline_s = o.deadline_s;
        c.connect_timeout_s = o.connect_timeout_s;
        c.wait_mode = o.wait_mode;
        c.spin_s = o.spin_s;
        attitude_error e{};
        attitude_client* raw = nullptr;
        if (attitude_client_connect(&c, &raw, &e)) return Error::of(e);
        out = Client(raw);
        return Error{};
    }
    /// Connects; throws Failure.
    static Client connect(const Options& o) {
        Client c;
        Error e = try_connect(o, c);
        if (e) throw Failure(e);
        return c;
    }
    Client() = default;
    Client(Client&& o) noexcept : client_(std::exchange(o.client_, nullptr)) {}
    Client& operator=(Client&& o) noexcept {
        if (this != &o) {
            attitude_client_free(client_);
            client_ = std::exchange(o.client_, nullptr);
        }
        return *this;
    }
    Client(const Client&) = delete;
    Client& operator=(const Client&) = delete;
    ~Client() { attitude_client_free(client_); }

    /// Creates a plant; errors as a value.
    Error try_create(const std::string& model, const std::vector<std::pair<std::string, double>>& overrides, double rtol,
                     Plant& out) noexcept {
        std::vector<attitude_named_value> v;
        for (const auto& o : overrides) v.push_back(attitude_named_value{o.first.c_str(), o.second});
        attitude_error e{};
        attitude_plant* p = nullptr;
        if (attitude_plant_create(client_, model.c_str(), v.data(), v.size(), rtol, &p, &e)) return Error::of(e);
        out = Plant(client_, p);
        return Error{};
    }
    /// Creates a plant; throws Failure.
    Plant create(const std::string& model, const std::vector<std::pair<std::string, double>>& overrides = {},
                 double rtol = 0.0) {
        Plant p;
        Error e = try_create(model, overrides, rtol, p);
        if (e) throw Failure(e);
        return p;
    }

    /// Drives a plant another client created, by its handle and model (a campaign's
    /// external controller is handed ATTITUDE_PLANT and ATTITUDE_MODEL); errors as a value.
    Error try_attach(uint64_t handle, const std::string& model, Plant& out) noexcept {
        attitude_error e{};
        attitude_plant* p = nullptr;
        if (attitude_plant_attach(client_, handle, model.c_str(), &p, &e)) return Error::of(e);
        out = Plant(client_, p, false);
        return Error{};
    }
    /// Drives a plant another client created; throws Failure.
    Plant attach(uint64_t handle, const std::string& model) {
        Plant p;
        Error e = try_attach(handle, model, p);
        if (e) throw Failure(e);
        return p;
    }

private:
    explicit Client(attitude_client* c) : client_(c) {}
    attitude_client* client_ = nullptr;
};

}  // namespace attitude

#endif  // ATTITUDE_PLANT_HPP
