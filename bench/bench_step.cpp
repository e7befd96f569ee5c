// Cost per step: microseconds per step and strain units per wall-second for a set of scenes,
// all measured in the same run (medians of repeats). Usage:
//   bench_step [--particles N[,N...]] [--phi P[,P...]] [--mu M[,M...]] [--integrator I[,I...]]
//              [--seconds S] [--repeats R]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "engine/simulation.hpp"

using namespace shearfarm;

namespace {
template <class T>
std::vector<T> list(const char* s) {
  std::vector<T> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::stringstream is(item);
    T v;
    is >> v;
    out.push_back(v);
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<int> ns{500};
  std::vector<double> phis{0.40, 0.50, 0.55}, mus{0.0, 0.5};
  std::vector<std::string> integrators{"explicit"};
  double seconds = 2.0;
  int repeats = 3;
  const char* usage =
      "usage: bench_step [--particles N[,N...]] [--phi P[,P...]] [--mu M[,M...]] [--integrator I[,I...]]\n"
      "                  [--seconds S] [--repeats R]\n"
      "Prints microseconds per step and strain per wall-second of each scene (OS gamma0 0.5 from a\n"
      "settled random packing), medians of R timings of S wall-seconds, all in this run.\n"
      "Defaults: N 500, phi 0.40,0.50,0.55, mu 0,0.5, integrator explicit, S 2, R 3.\n";
  for (int a = 1; a < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--help" || k == "-h") {
      std::fputs(usage, stdout);
      return 0;
    }
    if (a + 1 >= argc) {
      std::fprintf(stderr, "bench_step: %s needs a value\n%s", k.c_str(), usage);
      return 2;
    }
    if (k == "--particles") ns = list<int>(argv[a + 1]);
    else if (k == "--phi") phis = list<double>(argv[a + 1]);
    else if (k == "--mu") mus = list<double>(argv[a + 1]);
    else if (k == "--integrator") integrators = list<std::string>(argv[a + 1]);
    else if (k == "--seconds") seconds = std::atof(argv[a + 1]);
    else if (k == "--repeats") repeats = std::atoi(argv[a + 1]);
    else {
      std::fprintf(stderr, "bench_step: unknown option %s\n%s", k.c_str(), usage);
      return 2;
    }
  }
  if (!(seconds > 0) || repeats < 1) {
    std::fprintf(stderr, "bench_step: --seconds must be > 0 and --repeats >= 1\n");
    return 2;
  }
  std::printf("%-11s %6s %5s %4s %12s %14s %14s %10s\n", "integrator", "N", "phi", "mu", "dt", "us/step", "strain/s", "us/step/N");
  for (const auto& integ : integrators)
    for (int n : ns)
      for (double phi : phis)
        for (double mu : mus) {
          Scene s;
          s.protocol = Protocol::oscillatory;
          s.gamma0 = 0.5;
          s.phi = phi;
          s.mu = mu;
          s.particles = n;
          s.preshear_strain = 0.0;
          s.strain = 1e6;
          s.integrator = integrator_from_string(integ);
          try {
            Simulation sim(s);
            sim.advance(0.5);   // settle the random start (contacts form), not timed
            std::vector<double> us;
            double dt = sim.time_step();
            for (int r = 0; r < repeats; ++r) {
              const long long k0 = sim.steps();
              const auto t0 = std::chrono::steady_clock::now();
              sim.advance(seconds);
              const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
              us.push_back(1e6 * w / static_cast<double>(sim.steps() - k0));
            }
            std::sort(us.begin(), us.end());
            const double med = us[us.size() / 2];
            const double strain_per_s = dt * s.shear_rate / (med * 1e-6);
            std::printf("%-11s %6d %5.2f %4.1f %12.4g %14.2f %14.4g %10.4f\n", integ.c_str(), n, phi, mu, dt, med, strain_per_s, med / n);
          } catch (const std::exception& e) {
            std::printf("%-11s %6d %5.2f %4.1f failed: %s\n", integ.c_str(), n, phi, mu, e.what());
          }
          std::fflush(stdout);
        }
  return 0;
}
