// bench_flight: where the time of one quadrotor flight goes, against its
// floor. The floor is the right-hand-side evaluations the stepper needed in
// that flight (counted by the integrator), timed alone on the flight's own
// states and rotor speeds; beside it the controller and the reference
// look-ups, timed alone the same way; what remains of the flight is the
// stepper (GSL's rk8pd stages, error estimate and step-size control) and the
// flight loop. Each round times the flight and the parts back to back; the
// medians over rounds are printed as rows of bench_optimizer's Markdown table.
//
//   bench_flight [--quick]
//
// A benchmark, not a test: tests/bench/run.sh runs it. Links the library's
// static archive (the models' internals).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

#include "models/cascaded_pd_controller.hpp"
#include "models/flight.hpp"
#include "models/quadrotor.hpp"
#include "models/quadrotor_dynamics.hpp"
#include "models/zoh_integrator.hpp"

using namespace libnpgpe::models;

namespace {

volatile double sink;

double now()
{
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void row(const char *measure, const char *lib, const char *floor, const char *ratio)
{
    std::printf("| %s | %s | %s | %s | |\n", measure, lib, floor, ratio);
}

} // namespace

int main(int argc, char **argv)
{
    const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
    const double rho0[6] = {1.0, -1.0, 80.0, 0.8, 0.8, 1.6};

    // The handle's flight, recorded: its states are where the parts are timed.
    Quadrotor quad(NPGPE_DISTANCE_L1);
    const std::size_t steps = quad.steps();
    std::vector<double> rows((steps + 1) * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS);
    const FlightResult recorded = quad.fly(rho0, rows.data());

    // The same flight on an integrator of our own, whose evaluations we can count.
    FlightSetup setup;
    setup.params = quad.params();
    setup.reference = quad.reference();
    std::memcpy(setup.initial_state, &rows[1], sizeof setup.initial_state);
    ZohIntegrator integrator;
    const FlightResult mine = fly(setup, integrator, rho0, nullptr);
    const unsigned long evaluations = integrator.evaluations();
    if (mine.ret != recorded.ret || mine.rows != recorded.rows) {
        std::fprintf(stderr, "bench_flight: the rebuilt flight differs from the handle's "
                             "(%.17g vs %.17g): its settings have moved\n",
                     mine.ret, recorded.ret);
        return 1;
    }

    // The controller's inputs and outputs at each control step.
    const std::size_t flown = recorded.rows - 1;
    std::vector<ReferencePoint> refs(flown);
    std::vector<RotorTerms> terms(flown);
    std::vector<double> omegas(4 * flown);
    std::size_t cursor = 0;
    for (std::size_t k = 0; k < flown; ++k) {
        refs[k] = setup.reference.at(double(k) * setup.settings.control_period, cursor);
        const double *s = &rows[k * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS + 1];
        cascaded_pd_control(setup.params, setup.shape, rho0, s, refs[k], &omegas[4 * k]);
        terms[k] = rotor_terms(setup.params, &omegas[4 * k]);
    }

    const int rounds = quick ? 5 : 31;
    std::vector<double> t_flight, t_rhs, t_control, t_reference, ratio;
    double ds[STATE_DIM];
    for (int r = 0; r < rounds; ++r) {
        double t0 = now();
        sink = fly(setup, integrator, rho0, nullptr).ret;
        const double tf = now() - t0;

        // The evaluations of the flight, spread over its control steps in order.
        t0 = now();
        for (unsigned long n = 0; n < evaluations; ++n) {
            const std::size_t k = std::size_t(n * flown / evaluations);
            quadrotor_derivative(&rows[k * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS + 1], terms[k], ds);
            sink = ds[VZ];
        }
        const double tr = now() - t0;

        t0 = now();
        double omega[4];
        for (std::size_t k = 0; k < flown; ++k) {
            cascaded_pd_control(setup.params, setup.shape, rho0,
                                &rows[k * NPGPE_QUADROTOR_TRAJECTORY_COLUMNS + 1], refs[k], omega);
            sink = omega[0];
        }
        const double tc = now() - t0;

        t0 = now();
        cursor = 0;
        for (std::size_t k = 0; k < flown; ++k)
            sink = setup.reference.at(double(k + 1) * setup.settings.control_period, cursor).pos[0];
        const double tp = now() - t0;

        t_flight.push_back(tf);
        t_rhs.push_back(tr);
        t_control.push_back(tc);
        t_reference.push_back(tp);
        ratio.push_back(tf / tr);
    }

    const double tf = median(t_flight), tr = median(t_rhs), tc = median(t_control),
                 tp = median(t_reference);
    char a[128], b[192], c[96], m[192];
    std::snprintf(m, sizeof m,
                  "one 40 s quadrotor flight, rho0, rk8pd 1e-9, %zu ZOH steps, profiled (us)", flown);
    std::snprintf(a, sizeof a, "%.0f", 1e6 * tf);
    std::snprintf(b, sizeof b, "%.0f (its %lu right-hand-side evaluations, %.1f per hold step, timed alone: %.1f ns each)",
                  1e6 * tr, evaluations, double(evaluations) / double(flown), 1e9 * tr / double(evaluations));
    std::snprintf(c, sizeof c, "%.2f", median(ratio));
    row(m, a, b, c);
    std::snprintf(m, sizeof m, "where a flight goes: right-hand side / controller / reference / stepper and loop (%% of the flight)");
    std::snprintf(a, sizeof a, "%.0f / %.1f / %.1f / %.0f", 100.0 * tr / tf, 100.0 * tc / tf,
                  100.0 * tp / tf, 100.0 * (tf - tr - tc - tp) / tf);
    std::snprintf(b, sizeof b, "controller %.0f ns and reference %.0f ns per hold step, timed alone",
                  1e9 * tc / double(flown), 1e9 * tp / double(flown));
    row(m, a, b, "");
    return 0;
}
