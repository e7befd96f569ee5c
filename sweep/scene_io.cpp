#include "sweep/scene_io.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <vector>

#include <fmt/format.h>
#include <xxhash.h>

namespace shearfarm {
namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& what) { throw InputError(what); }

void check_range(double x, std::string_view name, const Limits& limits) {
  if (!limits.contains(x)) bad(fmt::format("{} is outside the allowed range {}", x, limits.describe(name)));
}

// Each type of parameter in and out of JSON. Readers throw InputError without the key prefix.
// null leaves a number alone (its default in scene_from_json): canonical parameters null what a
// protocol does not use (gamma0 in ss) and must read back; null clears an optional.
json value_json(double x) { return x; }
json value_json(int x) { return x; }
json value_json(std::uint64_t x) { return x; }
json value_json(bool x) { return x; }
json value_json(Protocol p) { return to_string(p); }
json value_json(IntegratorKind k) { return to_string(k); }
json value_json(NormalLaw law) { return to_string(law); }
json value_json(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }
json value_json(const std::optional<std::string>& x) { return x ? json(*x) : json(nullptr); }

double finite_number(const json& v, std::string_view name, const Limits& limits) {
  if (!v.is_number()) bad(fmt::format("expected a number, got {}", v.type_name()));
  const double x = v.get<double>();
  if (!std::isfinite(x)) bad("expected a finite number");
  check_range(x, name, limits);
  return x;
}

void read_value(const json& v, double& x, std::string_view name, const Limits& limits) {
  if (!v.is_null()) x = finite_number(v, name, limits);
}

void read_value(const json& v, std::optional<double>& x, std::string_view name, const Limits& limits) {
  if (v.is_null()) x = std::nullopt;
  else x = finite_number(v, name, limits);
}

void read_value(const json& v, int& x, std::string_view name, const Limits& limits) {
  if (!v.is_number_integer())
    bad(fmt::format("expected an integer, got {}", v.is_number() ? "a fractional number" : v.type_name()));
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<long long>::max()))
    bad("integer too large");
  const long long n = v.get<long long>();
  if (!limits.contains(double(n))) bad(fmt::format("{} is outside the allowed range {}", n, limits.describe(name)));
  x = static_cast<int>(n);
}

void read_value(const json& v, std::uint64_t& x, std::string_view, const Limits&) {
  if (!v.is_number_integer()) bad(fmt::format("expected an integer, got {}", v.type_name()));
  if (!v.is_number_unsigned() && v.get<long long>() < 0) bad("must be >= 0");
  x = v.get<std::uint64_t>();
}

void read_value(const json& v, bool& x, std::string_view, const Limits&) {
  if (!v.is_boolean()) bad(fmt::format("expected true or false, got {}", v.type_name()));
  x = v.get<bool>();
}

// Enumerations travel as their names; the engine's parser says what is allowed.
void read_value(const json& v, Protocol& x, std::string_view, const Limits&) {
  if (!v.is_string()) bad(fmt::format("expected a string, got {}", v.type_name()));
  x = protocol_from_string(v.get<std::string>());
}

void read_value(const json& v, IntegratorKind& x, std::string_view, const Limits&) {
  if (!v.is_string()) bad(fmt::format("expected a string, got {}", v.type_name()));
  x = integrator_from_string(v.get<std::string>());
}

void read_value(const json& v, NormalLaw& x, std::string_view, const Limits&) {
  if (!v.is_string()) bad(fmt::format("expected a string, got {}", v.type_name()));
  x = normal_law_from_string(v.get<std::string>());
}

void read_value(const json& v, std::optional<std::string>& x, std::string_view, const Limits&) {
  if (v.is_null()) x = std::nullopt;
  else if (v.is_string()) x = v.get<std::string>();
  else bad(fmt::format("expected a string, got {}", v.type_name()));
}

json null_if_nan(double x) { return std::isnan(x) ? json(nullptr) : json(x); }

void put(json& j, const std::string& name, const Estimate& e) {
  j[name] = null_if_nan(e.value);
  j[name + "_err"] = null_if_nan(e.err);
}

void put(json& j, const std::string& name, const SplitEstimate& e) {
  put(j, name, e.total);
  put(j, name + "_hydro", e.hydro);
  put(j, name + "_contact", e.contact);
}

void put(json& j, const std::string& name, const Split& s) {
  j[name] = null_if_nan(s.total);
  j[name + "_hydro"] = null_if_nan(s.hydro);
  j[name + "_contact"] = null_if_nan(s.contact);
}

// Rounds every double inside j (recursively) to its canonical value.
void canonicalise_numbers(json& j) {
  if (j.is_number_float()) j = canonical_double(j.get<double>());
  else if (j.is_structured())
    for (auto& v : j) canonicalise_numbers(v);
}

std::string hash_hex(const std::string& text) {
  return fmt::format("{:016x}", XXH3_64bits(text.data(), text.size()));
}

}  // namespace

nlohmann::json scene_to_json(const Scene& s) {
  json j = json::object();
  for_each_scene_parameter([&](const auto& p) { j[std::string(p.name)] = value_json(s.*p.member); });
  return j;
}

void set_scene_field(Scene& s, std::string_view key, const nlohmann::json& value) {
  bool found = false;
  try {
    for_each_scene_parameter([&](const auto& p) {
      if (p.name != key) return;
      found = true;
      read_value(value, s.*p.member, p.name, p.limits);
    });
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", key, e.what()));
  } catch (const json::exception& e) {
    throw InputError(fmt::format("{}: {}", key, e.what()));
  }
  if (!found) throw InputError(fmt::format("{}: unknown scene parameter", key));
}

bool is_scene_field(std::string_view key) {
  bool found = false;
  for_each_scene_parameter([&](const auto& p) { found = found || p.name == key; });
  return found;
}

Scene scene_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw InputError("scene: expected a JSON object");
  Scene s;
  for (const auto& [key, value] : j.items()) set_scene_field(s, key, value);
  return s;
}

double canonical_double(double x) {
  if (x == 0.0 || !std::isfinite(x)) return x == 0.0 ? 0.0 : x;   // also folds -0 into 0
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.11e", x);   // 12 significant digits
  return std::strtod(buf, nullptr);
}

std::string canonical_number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", canonical_double(x));
  return buf;
}

nlohmann::json canonical_params(const Scene& s) {
  json j = scene_to_json(s);
  j["gamma0"] = s.protocol == Protocol::steady ? json(nullptr) : json(s.gamma0);
  j["theta0"] = s.protocol == Protocol::reversible_rotary ? json(s.theta0_value()) : json(nullptr);
  j["dt"] = s.time_step();
  j["dt_stretch"] = s.protocol == Protocol::oscillatory ? json(s.step_stretch()) : json(nullptr);
  for_each_scene_parameter([&](const auto& p) {
    if (p.role == KeyRole::state_unless_default && s.*p.member == p.default_value) j.erase(std::string(p.name));
  });
  canonicalise_numbers(j);
  return j;
}

Scene canonical_scene(const Scene& s) { return scene_from_json(canonical_params(s)); }

std::string canonical_text(const nlohmann::json& j) {
  switch (j.type()) {
    case json::value_t::number_float: return canonical_number(j.get<double>());
    case json::value_t::array: {
      std::string out = "[";
      for (std::size_t i = 0; i < j.size(); ++i) {
        if (i) out += ',';
        out += canonical_text(j[i]);
      }
      out += ']';
      return out;
    }
    case json::value_t::object: {   // nlohmann's object is a std::map: keys come sorted
      std::string out = "{";
      bool first = true;
      for (const auto& [key, value] : j.items()) {
        if (!first) out += ',';
        out += json(key).dump();
        out += ':';
        out += canonical_text(value);
        first = false;
      }
      out += '}';
      return out;
    }
    default: return j.dump();
  }
}

std::string run_key(const Scene& s) {
  const json keyed = {{"model", std::string(model_version)}, {"scene", canonical_params(s)}};
  return hash_hex(canonical_text(keyed));
}

namespace {
json preshear_params(const Scene& s) {
  json params = canonical_params(s);
  for_each_scene_parameter([&](const auto& p) {
    if (p.role == KeyRole::measurement) params.erase(std::string(p.name));
  });
  return params;
}
}  // namespace

std::string preshear_key(const Scene& s) {
  const json keyed = {{"model", std::string(model_version)}, {"preshear", preshear_params(s)}};
  return hash_hex(canonical_text(keyed));
}

std::string describe_scene(const Scene& s) {
  std::string out = fmt::format("{} phi={} mu={}", to_string(s.protocol), s.phi, s.mu);
  if (s.protocol != Protocol::steady) out += fmt::format(" gamma0={}", s.gamma0);
  if (s.protocol == Protocol::reversible_rotary) out += fmt::format(" theta0={:.4g}", s.theta0_value());
  return out + fmt::format(" N={} seed={}", s.particles, s.seed);
}

std::string run_checkpoint_owner(const Scene& s) {
  return fmt::format("run {}, model {}: {}\n{}", run_key(s), model_version, describe_scene(s),
                     canonical_text(canonical_params(s)));
}

std::string preshear_checkpoint_owner(const Scene& s) {
  return fmt::format("pre-shear {}, model {}: phi={} mu={} N={} seed={} dt={:.4g}\n{}", preshear_key(s), model_version,
                     s.phi, s.mu, s.particles, s.seed, s.time_step(), canonical_text(preshear_params(s)));
}

std::string owner_summary(std::string_view owner) {
  const std::string_view first = owner.substr(0, owner.find('\n'));
  return first.empty() ? std::string("an unnamed owner") : std::string(first);
}

nlohmann::json result_to_json(const RunResult& r) {
  json j = json::object();
  put(j, "eta_prime", r.eta_prime);
  put(j, "eta_dprime", r.eta_dprime);
  put(j, "eta_star", r.eta_star);
  put(j, "N1", r.N1);
  put(j, "N2", r.N2);
  put(j, "Z", r.Z);
  put(j, "D_eff", r.D_eff);
  put(j, "D_x", r.D_x);
  put(j, "D_y", r.D_y);
  put(j, "D_z", r.D_z);
  j["msd_slope"] = null_if_nan(r.msd_slope);
  j["transient_cycles"] = r.transient_cycles;
  j["cycles"] = r.cycles;
  j["steps"] = r.steps;
  j["strain"] = null_if_nan(r.strain);
  j["wall_seconds"] = null_if_nan(r.wall_seconds);
  j["dt"] = null_if_nan(r.dt);
  return j;
}

nlohmann::json cycle_to_json(const CycleRecord& c) {
  json j = json::object();
  j["cycle"] = c.cycle;
  j["strain"] = null_if_nan(c.strain);
  j["wall_seconds"] = null_if_nan(c.wall_seconds);
  put(j, "eta_prime", c.eta_prime);
  put(j, "eta_dprime", c.eta_dprime);
  put(j, "eta_star", c.eta_star);
  put(j, "N1", c.N1);
  put(j, "N2", c.N2);
  j["Z"] = null_if_nan(c.Z);
  j["eta_star_running"] = null_if_nan(c.eta_star_running);
  j["eta_star_running_err"] = null_if_nan(c.eta_star_running_err);
  return j;
}

nlohmann::json msd_to_json(const MsdPoint& m) {
  return {{"lag", m.lag},          {"strain", null_if_nan(m.strain)}, {"msd", null_if_nan(m.msd)},
          {"msd_x", null_if_nan(m.x)}, {"msd_y", null_if_nan(m.y)},       {"msd_z", null_if_nan(m.z)}};
}

}  // namespace shearfarm
