// The lane engine, templated on the pack type P (lane_pack.hpp, or the AVX2 pack) and on the
// number of space dimensions D (2: the launch plane x-z, 3: space). Included by exactly one
// translation unit per pack type, which compiles it for that instruction set.
//
// Each formula repeats the scalar code's operations in the scalar code's order (dynamics.hpp,
// integrators.hpp): the planar right-hand side drops only terms that are exactly zero in the
// plane (y = vy = 0, omega along y), so the bits match the 6-component stepper's.
#pragma once

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <type_traits>

#include "spinflight/flight.hpp"
#include "spinflight/integrators.hpp"
#include "spinflight/lanes.hpp"

// The SIMD packs' right-hand side is inlined into every stage: a call per stage spills the packs
// (GCC leaves some of the fifteen calls out of line on its own). Not the portable packs': their
// fifteen copies of four scalar lanes outgrow the instruction cache.
#if defined(__GNUC__) || defined(__clang__)
#define SPINFLIGHT_LANE_INLINE [[gnu::always_inline]] inline
#else
#define SPINFLIGHT_LANE_INLINE inline
#endif

namespace spinflight::lanes {

// A pack asks for the inlined right-hand side with `static constexpr bool inline_rhs = true`.
template <class P, class = void>
struct inlines_rhs : std::false_type {};
template <class P>
struct inlines_rhs<P, std::void_t<decltype(P::inline_rhs)>> : std::bool_constant<P::inline_rhs> {};

template <class P, int D>
class Engine {
public:
    static constexpr int W = P::width;
    static constexpr int N = 2 * D;  // state components: D positions, then D velocities

    // `dense_always`: every DOP853 step gets its interpolant from the lanes (a caller that
    // samples the flight on a grid or looks for plane crossings).
    Engine(Method method, const Source& source, const Sink& sink, const std::atomic<bool>* cancel,
           bool dense_always = false)
        : method_(method), source_(source), sink_(sink), cancel_(cancel), dense_always_(dense_always) {}

    void run() {
        for (int l = 0; l < W; ++l) refill(l);
        for (;;) {
            if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) return;
            int live = 0;
            for (int l = 0; l < W; ++l) {
                while (active_[l] && !prepare(l)) {
                    sink_(row_[l], *lane_[l]);
                    refill(l);
                }
                live += active_[l] ? 1 : 0;
            }
            if (live == 0) return;
            trial();
            for (int l = 0; l < W; ++l) {
                if (!active_[l]) continue;
                if (!conclude(l)) continue;  // rejected: the lane retries with a smaller step
                if (lane_[l]->finished()) {
                    sink_(row_[l], *lane_[l]);
                    refill(l);
                }
            }
        }
    }

    // One flight, the caller's, through lane 0 (the other lanes idle); `on_step` sees it after
    // every step the lane hands over. The source and sink are not used.
    template <class OnStep>
    void run_one(FlightStepper& fs, const OnStep& on_step) {
        for (int l = 1; l < W; ++l) refill_idle(l);
        lane_[0] = &fs;
        active_[0] = true;
        load_lane(0);
        while (prepare(0)) {
            trial();
            if (!conclude(0)) continue;  // rejected: retry with the smaller step
            on_step(fs);
            if (fs.finished()) return;
        }
    }

    // Seconds per right-hand-side evaluation and lane along a dependent chain (as in
    // integration, each input depends on the last output), with every lane flying the source's
    // first flight. For the benchmarks.
    double time_rhs(std::size_t evaluations) {
        for (int l = 0; l < W; ++l) refill(l);
        P y[N], dy[N];
        load(y_, y);
        const P step = P::broadcast(1e-7);
        const std::clock_t t0 = std::clock();  // CPU time: the machine may be shared
        for (std::size_t i = 0; i < evaluations; ++i) {
            rhs(y, dy);
            for (int c = 0; c < N; ++c) y[c] = y[c] + step * dy[c];
        }
        const std::clock_t t1 = std::clock();
        store(y, y1_);
        for (int c = 0; c < N; ++c)
            if (!std::isfinite(y1_[c][0])) throw std::runtime_error("lanes time_rhs diverged");
        return static_cast<double>(t1 - t0) / CLOCKS_PER_SEC / static_cast<double>(evaluations) / W;
    }

private:
    // Index in the 6-component state of lane component c.
    static constexpr int full(int c) {
        if (D == 3) return c;
        constexpr int map[4] = {0, 2, 3, 5};
        return map[c];
    }

    // Per-lane constants of the right-hand side.
    enum Param {
        k_air, minus_gravity, wind_x, wind_y, wind_z, omega_x, omega_y, omega_z,
        omega_x0, omega_z0,  // omega_x * 0 and omega_z * 0: the cross product's zero terms
        inv_w, inv_w52, stepanek_k, cd_scale, cl_scale, cd_fixed, cl_fixed, use_fit, rtol, atol,
        ground_z, net_x, speed_lo, speed_hi,  // what the screen for events and validity needs
        param_count
    };

    void trial() {
        if (method_ == Method::rk4) {
            rk4_trial();
            screen_quiet(k_[0]);
        } else if (method_ == Method::adaptive) {
            dop853_trial();
            screen_quiet(k_[12]);
            dop853_extension();
        } else {
            dopri5_trial();
            screen_quiet(k_[6]);
        }
    }

    // An idle lane still computes: give it harmless values (no vacuum of 0/0 in the power,
    // which would send the pack to the scalar fallback).
    void refill_idle(int l) {
        active_[l] = false;
        lane_[l] = nullptr;
        for (int i = 0; i < param_count; ++i) param_[i][l] = 0.0;
        param_[stepanek_k][l] = 1.0;
        h_[l] = 0.0;
        clear_bit(apex_open_, l);
        clear_bit(net_open_, l);
        clear_bit(bounded_, l);
        clear_bit(spin_ok_, l);
        clear_bit(to_limit_, l);
        t0_[l] = t1_[l] = 0.0;
    }

    static void set_bit(int& mask, int l, bool on) {
        mask = on ? (mask | (1 << l)) : (mask & ~(1 << l));
    }
    static void clear_bit(int& mask, int l) { set_bit(mask, l, false); }

    void refill(int l) {
        active_[l] = false;
        slot_[l].reset();
        std::size_t row = 0;
        if (!source_(slot_[l], row)) {
            refill_idle(l);
            return;
        }
        active_[l] = true;
        row_[l] = row;
        lane_[l] = &*slot_[l];
        load_lane(l);
    }

    // The lane's constants and state from its flight's stepper.
    void load_lane(int l) {
        const FlightStepper& fs = *lane_[l];
        const Scenario& s = fs.scenario();
        const Dynamics& dyn = fs.dynamics();
        const double w = dyn.launch_surface_speed();
        const bool fit = s.aero == AeroModel::stepanek && w > 0.0;
        const Vec3& om = dyn.omega();
        const Vec3& wind = dyn.wind();
        double* p = &param_[0][0];
        auto set = [&](Param i, double value) { p[i * W + l] = value; };
        set(k_air, dyn.k());
        set(minus_gravity, -s.gravity);  // as in Dynamics' gravity vector
        set(wind_x, wind[0]);
        set(wind_y, wind[1]);
        set(wind_z, wind[2]);
        set(omega_x, om[0]);
        set(omega_y, om[1]);
        set(omega_z, om[2]);
        set(omega_x0, om[0] * 0.0);
        set(omega_z0, om[2] * 0.0);
        // As Dynamics computes them, so that the bits agree.
        set(inv_w, dyn.inverse_surface_speed());
        set(inv_w52, dyn.inverse_surface_speed_52());
        set(stepanek_k, s.stepanek_k);
        set(cd_scale, s.cd_scale);
        set(cl_scale, s.cl_scale);
        // Coefficients where the fit is not used: the constant model, or Stepanek without spin.
        if (s.aero == AeroModel::constant) {
            set(cd_fixed, s.cd);
            set(cl_fixed, s.cl);
        } else {
            set(cd_fixed, s.cd_scale * 0.508);
            set(cl_fixed, s.cl_scale * 0.0);
        }
        set(use_fit, fit ? 1.0 : 0.0);
        set(rtol, s.rtol);
        set(atol, s.atol);
        set(ground_z, fs.ground_height());
        set(net_x, s.net_x);
        const ValidityRange range = validity_range(s);
        set(speed_lo, range.bounded ? range.speed_min : 0.0);
        set(speed_hi, range.bounded ? range.speed_max : 0.0);
        set_bit(bounded_, l, fs.state().validity.bounded);
        // The spin against the fitted range, fixed for the flights the lanes take (no decay).
        const double rpm = fs.state().validity.spin_rpm;
        set_bit(spin_ok_, l, !(rpm < range.spin_min || rpm > range.spin_max));
        load_state(l);
    }

    void load_state(int l) {
        const StepperState& st = lane_[l]->state();
        for (int c = 0; c < N; ++c) {
            y_[c][l] = st.y[full(c)];
            f_[c][l] = st.f[full(c)];
        }
        set_bit(apex_open_, l, !st.apex.found);
        set_bit(net_open_, l, !st.net.found);
        t0_[l] = st.t;
        fresh_[l] = true;
    }

    // Sets the lane's step size for this round; false when its flight has ended.
    bool prepare(int l) {
        FlightStepper& fs = *lane_[l];
        if (fresh_[l]) {
            if (!fs.step_due()) return false;
            if (method_ == Method::rk4) {
                t1_[l] = fs.rk4_step_end();
                h_[l] = t1_[l] - fs.state().t;
            } else {
                trial_[l] = fs.start_trial();
                evaluations_[l] = 0;
                set_bit(to_limit_, l, trial_[l].to_limit);
            }
            fresh_[l] = false;
        }
        if (method_ != Method::rk4) {
            if (!fs.trial_size_ok(trial_[l])) return false;
            h_[l] = trial_[l].h;
        }
        return true;
    }

    // Hands the lane's trial to its stepper; false when rejected.
    bool conclude(int l) {
        FlightStepper& fs = *lane_[l];
        const bool quiet = (quiet_ >> l) & 1;
        double t1;
        if (method_ == Method::rk4) {
            t1 = fs.rk4_step_end();
            if (quiet) return conclude_quiet(l, t1, k_[0], 4, nullptr);
            hint_events(l);
            fs.accept_step(t1, state6(y1_, l), state6(k_[0], l), h_[l], 4, nullptr, nullptr);
        } else {
            evaluations_[l] += method_ == Method::adaptive ? 12 : 6;
            const bool settled = method_ == Method::adaptive
                                     ? fs.settle_trial(trial_[l], error_[l], power_[l], t1)
                                     : fs.settle_trial(trial_[l], error_[l], t1);
            if (!settled) return false;
            if (quiet && method_ == Method::adaptive)
                return conclude_quiet(l, t1, k_[12], evaluations_[l], nullptr);
            if (method_ == Method::adaptive) {
                // The interpolant where the screen asked for it (straight into the stepper's
                // store); the stages themselves are not handed over: a step whose interpolant is
                // needed after all has them redone by its stepper.
                const Dop853Dense* dense = nullptr;
                if ((dense_lanes_ >> l) & 1) {
                    Dop853Dense& d = fs.dense853_store();
                    d.y0 = fs.state().y;
                    for (int r = 0; r < 7; ++r) put6(extension_[r], l, d.coef[r]);
                    dense = &d;
                }
                hint_events(l);
                fs.accept_step(t1, state6(y1_, l), state6(k_[12], l), h_[l], evaluations_[l], nullptr,
                               nullptr, dense);
            } else {
                DormandPrinceStep d;
                d.y1 = state6(y1_, l);
                d.f1 = state6(k_[6], l);
                d.error = error_[l];
                for (int j = 0; j < 5; ++j) d.dense[j] = state6(dense_[j], l);
                if (quiet) return conclude_quiet(l, t1, k_[6], evaluations_[l], &d);
                hint_events(l);
                fs.accept_step(t1, d.y1, d.f1, h_[l], evaluations_[l], nullptr, &d);
            }
        }
        if (!fs.finished()) load_state(l);
        return true;
    }

    // The events the screen ruled out for the step the lane is about to hand over.
    void hint_events(int l) {
        if (dense_always_) return;  // simulate() with samples or planes: the stepper screens all
        unsigned events = 0;
        if ((quiet_ground_ >> l) & 1) events |= FlightStepper::quiet_ground;
        if ((quiet_apex_ >> l) & 1) events |= FlightStepper::quiet_apex;
        if ((quiet_net_ >> l) & 1) events |= FlightStepper::quiet_net;
        lane_[l]->hint_quiet_events(events);
    }

    // A step the screen has shown quiet: its bookkeeping without the stepper's searches, and the
    // lane carries on from its own end state.
    bool conclude_quiet(int l, double t1, const double (&f1)[N][W], std::int64_t evaluations,
                        const DormandPrinceStep* dopri5) {
        lane_[l]->accept_quiet_step(t1, state6(y1_, l), state6(f1, l), h_[l], evaluations, dopri5,
                                    speed1_[l], (inside1_ >> l) & 1);
        for (int c = 0; c < N; ++c) {
            y_[c][l] = y1_[c][l];
            f_[c][l] = f1[c][l];
        }
        t0_[l] = t1;
        fresh_[l] = true;
        return true;
    }

    // Which lanes' trial steps are quiet, decided in the arithmetic of the stepper's own tests
    // (locate_events' may_hold_event for ground, apex and net, update_validity's short path), so
    // that the stepper would find exactly what the screen finds: accepted, finite, not the step
    // to the time limit, no crossing and no turning point the Hermite data admit, and for a
    // bounded model no sign change of u.a and the speed on one side of the range at both ends.
    // A lane the screen cannot decide exactly (b = 0 below, where the sign of a zero matters) is
    // left to the stepper. f1 = f(y1).
    void screen_quiet(const double (&f1_lanes)[N][W]) {
        auto B = [](double x) { return P::broadcast(x); };
        const P zero = B(0.0);
        P y0[N], y1[N], f0[N], f1[N];
        load(y_, y0);
        load(y1_, y1);
        load(f_, f0);
        load(f1_lanes, f1);
        const P t0 = P::load(t0_);
        P t1;
        if (method_ == Method::rk4) {
            t1 = P::load(t1_);
        } else {
            t1 = t0 + P::load(h_);  // settle_trial's end of a step short of the time limit
        }
        const P h = t1 - t0;  // EventEnds' t1 - t0
        const int hpos = bits(h > zero);
        // Lanes where may_hold_event(rule, {t0, t1, g0, g1, d0, d1}) may be true.
        auto busy = [&](bool falling, const P& g0, const P& g1, const P& d0, const P& d1) {
            const int cross = falling ? bits((g0 >= zero) & (g1 < zero)) | (bits(g0 > zero) & ~bits(g1 != zero))
                                      : bits((g0 < zero) & (g1 >= zero));
            const int one = bits((d0 * d1) < zero);
            const P m0 = h * d0, m1 = h * d1, Dg = g1 - g0;
            const P a = B(3.0) * ((m0 + m1) - B(2.0) * Dg);
            const P b = B(2.0) * ((B(3.0) * Dg - B(2.0) * m0) - m1);
            const P disc = b * b - (B(4.0) * a) * m0;
            const int roots = bits(a != zero) & bits(disc > zero);
            const P sq = sqrt(max(disc, zero));  // used only where disc > 0
            const P q = B(-0.5) * (b + select(b < zero, zero - sq, sq));  // copysign for b != 0
            const P r0 = q / a, r1 = select(q != zero, m0 / q, r0);
            const auto swap = r0 > r1;
            const int inside = bits((select(swap, r1, r0) > zero) & (select(swap, r0, r1) < B(1.0)));
            const int unsure = ~bits(b != zero);
            return cross | (hpos & (one | (roots & (inside | unsure))));
        };
        constexpr int zc = D - 1, vxc = D, vzc = 2 * D - 1;
        const P gz = param(ground_z), nx = param(net_x);
        const int ground = busy(true, y0[zc] - gz, y1[zc] - gz, y0[vzc], y1[vzc]);
        const int apex = apex_open_ & busy(true, y0[vzc], y1[vzc], f0[vzc], f1[vzc]);
        const int net = net_open_ & busy(false, y0[0] - nx, y1[0] - nx, y0[vxc], y1[vxc]);
        // For the other steps, the events the stepper need not screen (exact only where the
        // step's end is t0 + h, as the screen assumed).
        const int exact = method_ == Method::rk4 ? ~0 : ~to_limit_;
        quiet_ground_ = exact & ~ground;
        quiet_apex_ = exact & ~apex;
        quiet_net_ = exact & ~net;
        int noisy = ground | apex | net;
        auto not_finite = (y1[0] - y1[0]) != zero;
        for (int c = 1; c < N; ++c) not_finite = not_finite | ((y1[c] - y1[c]) != zero);
        noisy |= bits(not_finite);
        // The validity: |u| at both ends as Dynamics::air_speed, u.a as update_validity's dot
        // products (Eigen's order; in the plane the y terms are exact zeros).
        const Param wind3[3] = {wind_x, wind_y, wind_z}, wind2[2] = {wind_x, wind_z};
        P p0, p1, uu0, uu1;
        for (int c = 0; c < D; ++c) {
            const P w = param(D == 3 ? wind3[c] : wind2[c]);
            const P u0 = y0[D + c] - w, u1 = y1[D + c] - w;
            p0 = c == 0 ? u0 * f0[D] : p0 + u0 * f0[D + c];
            p1 = c == 0 ? u1 * f1[D] : p1 + u1 * f1[D + c];
            uu0 = c == 0 ? u0 * u0 : uu0 + u0 * u0;
            uu1 = c == 0 ? u1 * u1 : uu1 + u1 * u1;
        }
        const P s0 = sqrt(uu0), s1 = sqrt(uu1), lo = param(speed_lo), hi = param(speed_hi);
        s1.store(speed1_);
        const auto in0 = (s0 >= lo) & (s0 <= hi), in1 = (s1 >= lo) & (s1 <= hi);
        inside1_ = bits(in1) & spin_ok_;
        int turns = bits(in0 ^ in1);
        if (method_ != Method::rk4) turns |= bits((p0 < zero) ^ (p1 < zero));
        noisy |= bounded_ & turns;
        int live = 0;
        for (int l = 0; l < W; ++l) live |= active_[l] ? (1 << l) : 0;
        if (method_ != Method::rk4) noisy |= to_limit_ | bits(P::load(error_) > B(1.0));
        quiet_ = dense_always_ ? 0 : live & ~noisy;
    }

    static void put6(const double (&v)[N][W], int l, State& s) {
        if (D == 2) {
            s[0] = v[0][l];
            s[1] = 0.0;
            s[2] = v[1][l];
            s[3] = v[2][l];
            s[4] = 0.0;
            s[5] = v[3][l];
        } else {
            for (int c = 0; c < N; ++c) s[c] = v[c][l];
        }
    }

    static State state6(const double (&v)[N][W], int l) {
        State s = State::Zero();
        for (int c = 0; c < N; ++c) s[full(c)] = v[c][l];
        return s;
    }

    P param(Param i) const { return P::load(&param_[i][0]); }

    // dy/dt for the packed states y (Dynamics::operator() without spin decay): inlined where the
    // pack asks for it, else left to the compiler.
    SPINFLIGHT_LANE_INLINE void rhs(const P* y, P* dy) const {
        if constexpr (inlines_rhs<P>::value) {
            rhs_body(y, dy);
        } else {
            rhs_call(y, dy);
        }
    }
    void rhs_call(const P* y, P* dy) const { rhs_body(y, dy); }

    SPINFLIGHT_LANE_INLINE void rhs_body(const P* y, P* dy) const {
        const P zero = P::broadcast(0.0);
        const P k = param(k_air);
        for (int c = 0; c < D; ++c) dy[c] = y[D + c];
        P ux, uy, uz, uu;
        if (D == 3) {
            ux = y[3] - param(wind_x);
            uy = y[4] - param(wind_y);
            uz = y[5] - param(wind_z);
            uu = (ux * ux + uy * uy) + uz * uz;
        } else {
            ux = y[2] - param(wind_x);
            uz = y[3] - param(wind_z);
            uu = ux * ux + uz * uz;  // (ux^2 + 0) + uz^2
        }
        const P v = sqrt(uu);
        // Stepanek with 1/w and w^(-5/2) precomputed, as in Dynamics.
        const P r = v * param(inv_w);
        const P r52 = (uu * sqrt(v)) * param(inv_w52);
        const auto fit = param(use_fit) > zero;
        const P cd = select(fit,
                            param(cd_scale) * (P::broadcast(0.508) +
                                               pow_minus_two_fifths(param(stepanek_k) +
                                                                    P::broadcast(4.196) * r52)),
                            param(cd_fixed));
        const P cl = select(fit,
                            param(cl_scale) / (P::broadcast(2.022) + P::broadcast(0.981) * r),
                            param(cl_fixed));
        const P drag = (k * cd) * v;
        const P g = param(minus_gravity);
        // Cross product omega x u (Eigen's order); in the plane uy = +0 and omega = (0, oy, 0).
        const P ox = param(omega_x), oy = param(omega_y), oz = param(omega_z);
        P n0, n1, n2, nn;
        if (D == 3) {
            n0 = oy * uz - oz * uy;
            n1 = oz * ux - ox * uz;
            n2 = ox * uy - oy * ux;
            nn = (n0 * n0 + n1 * n1) + n2 * n2;
        } else {
            n0 = oy * uz - param(omega_z0);
            n2 = param(omega_x0) - oy * ux;
            nn = n0 * n0 + n2 * n2;
        }
        const P lift = ((k * cl) * uu) / sqrt(nn);
        const auto has_lift = (cl != zero) & (nn > P::broadcast(1e-300));
        const auto moving = (uu > zero) & (k > zero);
        P ax = zero - drag * ux;
        P az = g - drag * uz;
        ax = select(has_lift, ax + lift * n0, ax);
        az = select(has_lift, az + lift * n2, az);
        if (D == 3) {
            P ay = zero - drag * uy;
            ay = select(has_lift, ay + lift * n1, ay);
            dy[3] = select(moving, ax, zero);
            dy[4] = select(moving, ay, zero);
            dy[5] = select(moving, az, g);
        } else {
            dy[2] = select(moving, ax, zero);
            dy[3] = select(moving, az, g);
        }
    }

    void load(const double (&v)[N][W], P* out) const {
        for (int c = 0; c < N; ++c) out[c] = P::load(&v[c][0]);
    }
    static void store(const P* in, double (&v)[N][W]) {
        for (int c = 0; c < N; ++c) in[c].store(&v[c][0]);
    }

    void rk4_trial() {
        // rk4_step with k1 = f at the current state, then f at the new one (the next k1).
        P y[N], k1[N], k2[N], k3[N], k4[N], t[N], f1[N];
        load(y_, y);
        load(f_, k1);
        const P h = P::load(h_);
        const P half = P::broadcast(0.5) * h;
        for (int c = 0; c < N; ++c) t[c] = y[c] + half * k1[c];
        rhs(t, k2);
        for (int c = 0; c < N; ++c) t[c] = y[c] + half * k2[c];
        rhs(t, k3);
        for (int c = 0; c < N; ++c) t[c] = y[c] + h * k3[c];
        rhs(t, k4);
        const P sixth = h / P::broadcast(6.0);
        const P two = P::broadcast(2.0);
        for (int c = 0; c < N; ++c)
            t[c] = y[c] + sixth * (((k1[c] + two * k2[c]) + two * k3[c]) + k4[c]);
        rhs(t, f1);
        store(t, y1_);
        store(f1, k_[0]);
    }

    // acc = sum_j a_ij k_j over j < i in dop853_combine's order, zero weights skipped, unrolled
    // at compile time (row I of the coupling matrix).
    template <int I, int J = 1>
    static void accumulate(const P (*k)[N], P* acc) {
        if constexpr (J < I) {
            if constexpr (dop853::a[I].w[J] != 0.0) {
                const P w = P::broadcast(dop853::a[I].w[J]);
                for (int c = 0; c < N; ++c) acc[c] = acc[c] + w * k[J][c];
            }
            accumulate<I, J + 1>(k, acc);
        }
    }
    // y0 + h * acc (dop853_combine), acc left holding the weighted sum.
    template <int I>
    static void combine(const P (*k)[N], const P* y0, const P& h, P* acc, P* out) {
        const P w0 = P::broadcast(dop853::a[I].w[0]);
        for (int c = 0; c < N; ++c) acc[c] = w0 * k[0][c];
        accumulate<I>(k, acc);
        for (int c = 0; c < N; ++c) out[c] = y0[c] + h * acc[c];
    }
    // Stages I..Last-1: k_i = f(y0 + h sum_j a_ij k_j).
    template <int I, int Last>
    void stages_from(P (*k)[N], const P* y0, const P& h, P* acc) const {
        if constexpr (I < Last) {
            P tmp[N];
            combine<I>(k, y0, h, acc, tmp);
            rhs(tmp, k[I]);
            stages_from<I + 1, Last>(k, y0, h, acc);
        }
    }

    void dop853_trial() {
        using namespace dop853;
        P y0[N], k[13][N], acc[N];
        load(y_, y0);
        load(f_, k[0]);
        const P h = P::load(h_);
        stages_from<1, stages>(k, y0, h, acc);
        P y1[N];
        combine<12>(k, y0, h, acc, y1);  // acc now holds the solution weights' sum: err3's start
        rhs(y1, k[12]);
        // Error (dop853_step): err5 on the fifth-order weights, err3 = acc - bhh terms.
        const P atol_ = param(atol), rtol_ = param(rtol);
        P s5 = P::broadcast(0.0), s3 = P::broadcast(0.0);
        const P zero = P::broadcast(0.0);
        for (int c = 0; c < N; ++c) {
            P e5c = P::broadcast(e5[0]) * k[0][c];
            for (int j = 5; j < stages; ++j) e5c = e5c + P::broadcast(e5[j]) * k[j][c];
            const P e3c = (zero + acc[c]) - ((P::broadcast(bhh1) * k[0][c] + P::broadcast(bhh2) * k[8][c]) +
                                             P::broadcast(bhh3) * k[11][c]);
            const P scale = atol_ + rtol_ * max(abs(y0[c]), abs(y1[c]));
            const P r5 = e5c / scale, r3 = e3c / scale;
            s5 = s5 + r5 * r5;
            s3 = s3 + r3 * r3;
        }
        const P den = s5 + P::broadcast(0.01) * s3;
        const P err = select(den > zero, (abs(h) * s5) / sqrt(den * P::broadcast(6.0)), zero);
        err.store(error_);
        // err^(-1/8) for the step control, as FlightStepper::dop853_error_power.
        (P::broadcast(1.0) / sqrt(sqrt(sqrt(err)))).store(power_);
        store(y1, y1_);
        for (int j = 0; j < 13; ++j) store(k[j], k_[j]);
    }

    // The continuous extension of dop853_dense (three more stages and seven coefficients), in the
    // same operations, for the accepted steps screen_quiet did not clear: only those can need
    // their interpolant. (A stepper that needs one it did not get redoes the step.)
    void dop853_extension() {
        using namespace dop853;
        auto B = [](double x) { return P::broadcast(x); };
        int live = 0;
        for (int l = 0; l < W; ++l) live |= active_[l] ? (1 << l) : 0;
        // Every accepted step the screen did not show quiet (quiet ones need none).
        const int want = live & ~quiet_ & ~bits(P::load(error_) > B(1.0));
        dense_lanes_ = want;
        if (want == 0) return;

        P y0[N], y1[N];
        load(y_, y0);
        load(y1_, y1);
        const P h = P::load(h_);
        P k[16][N], acc[N];
        for (int j = 0; j < 13; ++j) load(k_[j], k[j]);
        stages_from<13, 16>(k, y0, h, acc);
        P coef[7][N];
        for (int c = 0; c < N; ++c) {
            const P dy = y1[c] - y0[c];
            coef[0][c] = dy;
            coef[1][c] = h * k[0][c] - dy;
            coef[2][c] = B(2.0) * dy - h * (k[12][c] + k[0][c]);
        }
        for (int r = 0; r < 4; ++r) {
            for (int c = 0; c < N; ++c) acc[c] = B(d[r][0]) * k[0][c];
            for (int j = 5; j < 16; ++j) {
                const P w = B(d[r][j]);
                for (int c = 0; c < N; ++c) acc[c] = acc[c] + w * k[j][c];
            }
            for (int c = 0; c < N; ++c) coef[3 + r][c] = h * acc[c];
        }
        for (int r = 0; r < 7; ++r) store(coef[r], extension_[r]);
    }

    void dopri5_trial() {
        constexpr double a21 = 1.0 / 5.0;
        constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
        constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
        constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                         a54 = -212.0 / 729.0;
        constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                         a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
        constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                         b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
        constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                         e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
        constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                         d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                         d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
        auto B = [](double x) { return P::broadcast(x); };
        P y0[N], k1[N], k2[N], k3[N], k4[N], k5[N], k6[N], k7[N], t[N], y1[N];
        load(y_, y0);
        load(f_, k1);
        const P h = P::load(h_);
        for (int c = 0; c < N; ++c) t[c] = y0[c] + h * (B(a21) * k1[c]);
        rhs(t, k2);
        for (int c = 0; c < N; ++c) t[c] = y0[c] + h * (B(a31) * k1[c] + B(a32) * k2[c]);
        rhs(t, k3);
        for (int c = 0; c < N; ++c)
            t[c] = y0[c] + h * ((B(a41) * k1[c] + B(a42) * k2[c]) + B(a43) * k3[c]);
        rhs(t, k4);
        for (int c = 0; c < N; ++c)
            t[c] = y0[c] + h * (((B(a51) * k1[c] + B(a52) * k2[c]) + B(a53) * k3[c]) + B(a54) * k4[c]);
        rhs(t, k5);
        for (int c = 0; c < N; ++c)
            t[c] = y0[c] + h * ((((B(a61) * k1[c] + B(a62) * k2[c]) + B(a63) * k3[c]) + B(a64) * k4[c]) +
                                B(a65) * k5[c]);
        rhs(t, k6);
        for (int c = 0; c < N; ++c)
            y1[c] = y0[c] + h * ((((B(b1) * k1[c] + B(b3) * k3[c]) + B(b4) * k4[c]) + B(b5) * k5[c]) +
                                 B(b6) * k6[c]);
        rhs(y1, k7);
        const P atol_ = param(atol), rtol_ = param(rtol);
        P sum = B(0.0);
        P dense[5][N];
        for (int c = 0; c < N; ++c) {
            const P err = h * (((((B(e1) * k1[c] + B(e3) * k3[c]) + B(e4) * k4[c]) + B(e5) * k5[c]) +
                                B(e6) * k6[c]) + B(e7) * k7[c]);
            const P scale = atol_ + rtol_ * max(abs(y0[c]), abs(y1[c]));
            const P r = err / scale;
            sum = sum + r * r;
            dense[0][c] = y0[c];
            dense[1][c] = y1[c] - y0[c];
            dense[2][c] = h * k1[c] - dense[1][c];
            dense[3][c] = (dense[1][c] - h * k7[c]) - dense[2][c];
            dense[4][c] = h * (((((B(d1) * k1[c] + B(d3) * k3[c]) + B(d4) * k4[c]) + B(d5) * k5[c]) +
                                B(d6) * k6[c]) + B(d7) * k7[c]);
        }
        sqrt(sum / B(6.0)).store(error_);
        store(y1, y1_);
        store(k7, k_[6]);
        for (int j = 0; j < 5; ++j) store(dense[j], dense_[j]);
    }

    Method method_;
    const Source& source_;
    const Sink& sink_;
    const std::atomic<bool>* cancel_;
    bool dense_always_;
    // Bit l for lane l: its flight has no apex / net crossing yet; its model states a range.
    int apex_open_ = 0, net_open_ = 0, bounded_ = 0;
    int dense_lanes_ = 0;  // lanes whose interpolant this round's extension holds
    int spin_ok_ = 0;      // the spin is inside the model's fitted range
    int to_limit_ = 0;     // the lane's trial step ends at the time limit
    int quiet_ = 0;        // this round's trial step, if accepted, holds nothing to look for
    int inside1_ = 0;      // the speed at the trial step's end is inside the range, the spin too
    int quiet_ground_ = 0, quiet_apex_ = 0, quiet_net_ = 0;  // events the screen ruled out

    std::optional<FlightStepper> slot_[W];
    FlightStepper* lane_[W] = {};  // the flight in each lane (in slot_, or the caller's)
    std::size_t row_[W] = {};
    bool active_[W] = {};
    bool fresh_[W] = {};  // no trial of the next step made yet
    FlightStepper::Trial trial_[W];
    std::int64_t evaluations_[W] = {};

    alignas(64) double param_[param_count][W] = {};
    alignas(64) double y_[N][W] = {};
    alignas(64) double f_[N][W] = {};
    alignas(64) double h_[W] = {};
    alignas(64) double error_[W] = {};
    alignas(64) double power_[W] = {};   // DOP853: error^(-1/8)
    alignas(64) double t0_[W] = {};      // the lane's time (the start of its step)
    alignas(64) double t1_[W] = {};      // RK4: the end of the step on the grid
    alignas(64) double speed1_[W] = {};  // air speed at the trial step's end
    alignas(64) double y1_[N][W] = {};
    alignas(64) double k_[13][N][W] = {};
    alignas(64) double dense_[5][N][W] = {};
    alignas(64) double extension_[7][N][W] = {};
};

template <class P>
void run_engine(Shape shape, Method method, const Source& source, const Sink& sink,
                const std::atomic<bool>* cancel) {
    if (shape == Shape::planar) {
        Engine<P, 2>(method, source, sink, cancel).run();
    } else {
        Engine<P, 3>(method, source, sink, cancel).run();
    }
}

template <class P>
double engine_time_rhs(Shape shape, const Source& source, std::size_t evaluations) {
    const Sink sink = [](std::size_t, const FlightStepper&) {};
    if (shape == Shape::planar) return Engine<P, 2>(Method::adaptive, source, sink, nullptr).time_rhs(evaluations);
    return Engine<P, 3>(Method::adaptive, source, sink, nullptr).time_rhs(evaluations);
}

}  // namespace spinflight::lanes
