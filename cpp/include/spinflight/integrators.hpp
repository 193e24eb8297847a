// One-step methods: classic RK4 (the paper's method) and Dormand–Prince 5(4) with dense output.
#pragma once

#include <algorithm>
#include <cmath>

#include "spinflight/dynamics.hpp"

namespace spinflight {

// Classic fourth-order Runge–Kutta step of size h from time t (the paper's RKM4). f(t, y).
// k1 = f(t, y) is passed in where the caller already has it (the stepper keeps f at the current
// state); the arithmetic is the same either way.
template <class F>
State rk4_step(const F& f, double t, const State& y, double h, const State& k1) {
    const State k2 = f(t + 0.5 * h, y + (0.5 * h) * k1);
    const State k3 = f(t + 0.5 * h, y + (0.5 * h) * k2);
    const State k4 = f(t + h, y + h * k3);
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

template <class F>
State rk4_step(const F& f, double t, const State& y, double h) {
    return rk4_step(f, t, y, h, f(t, y));
}

// Dormand & Prince (1980) RK5(4)7M with the continuous extension of Hairer, Nørsett & Wanner
// ("Solving ODEs I", section II.6). First-same-as-last: the last stage is f at the new point.
struct DormandPrinceStep {
    State y1;        // fifth-order solution
    State f1;        // f(y1), the first stage of the next step
    double error;    // scaled RMS error estimate (accept when <= 1)
    State dense[5];  // coefficients of the dense-output polynomial

    // State at t0 + theta h, 0 <= theta <= 1 (fourth-order accurate, continuous).
    State at(double theta) const {
        const double s = 1.0 - theta;
        return dense[0] +
               theta * (dense[1] + s * (dense[2] + theta * (dense[3] + s * dense[4])));
    }
    // Component i of at(theta), the same operations.
    double component(double theta, int i) const {
        const double s = 1.0 - theta;
        return dense[0][i] +
               theta * (dense[1][i] + s * (dense[2][i] + theta * (dense[3][i] + s * dense[4][i])));
    }
};

template <class F>
DormandPrinceStep dormand_prince_step(const F& f, double t, const State& y0, const State& f0,
                                      double h, double rtol, double atol) {
    constexpr double a21 = 1.0 / 5.0;
    constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
    constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
    constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                     a54 = -212.0 / 729.0;
    constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                     a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
    constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                     b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
    // Difference between the fifth- and fourth-order weights.
    constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                     e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
    // Dense output weights.
    constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                     d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                     d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

    const State& k1 = f0;
    const State k2 = f(t + 0.2 * h, y0 + h * (a21 * k1));
    const State k3 = f(t + 0.3 * h, y0 + h * (a31 * k1 + a32 * k2));
    const State k4 = f(t + 0.8 * h, y0 + h * (a41 * k1 + a42 * k2 + a43 * k3));
    const State k5 = f(t + (8.0 / 9.0) * h, y0 + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4));
    const State k6 = f(t + h, y0 + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5));
    DormandPrinceStep out;
    out.y1 = y0 + h * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    out.f1 = f(t + h, out.y1);
    const State& k7 = out.f1;

    const State err = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double sum = 0.0;
    for (int i = 0; i < 6; ++i) {
        const double scale = atol + rtol * std::max(std::abs(y0[i]), std::abs(out.y1[i]));
        const double r = err[i] / scale;
        sum += r * r;
    }
    out.error = std::sqrt(sum / 6.0);

    out.dense[0] = y0;
    out.dense[1] = out.y1 - y0;
    out.dense[2] = h * k1 - out.dense[1];
    out.dense[3] = out.dense[1] - h * k7 - out.dense[2];
    out.dense[4] = h * (d1 * k1 + d3 * k3 + d4 * k4 + d5 * k5 + d6 * k6 + d7 * k7);
    return out;
}

}  // namespace spinflight

namespace spinflight {

// Dormand & Prince 8(5,3) "DOP853" (Hairer, Nørsett & Wanner, "Solving ODEs I", section II.10,
// and their code dop853): 12 stages for the eighth-order solution, an error estimate that blends
// fifth- and third-order embedded solutions, and a seventh-order continuous extension that costs
// three more stages, computed only in the steps where it is needed (events, samples).
namespace dop853 {

constexpr int stages = 12;

// Nodes c_i and the coupling matrix a_ij (row i holds the weights of stages 0..i-1); rows 12..15
// are the solution weights (row 12) and the three extra stages of the continuous extension.
constexpr double c[16] = {0.0,
                          0.526001519587677318785587544488e-01,
                          0.789002279381515978178381316732e-01,
                          0.118350341907227396726757197510,
                          0.281649658092772603273242802490,
                          0.333333333333333333333333333333,
                          0.25,
                          0.307692307692307692307692307692,
                          0.651282051282051282051282051282,
                          0.6,
                          0.857142857142857142857142857142,
                          1.0,
                          1.0,
                          0.1,
                          0.2,
                          0.777777777777777777777777777778};

struct Row {
    double w[15];
};

constexpr Row a[16] = {
    {{}},
    {{5.26001519587677318785587544488e-2}},
    {{1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2}},
    {{2.95875854768068491816892993775e-2, 0.0, 8.87627564304205475450678981324e-2}},
    {{2.41365134159266685502369798665e-1, 0.0, -8.84549479328286085344864962717e-1,
      9.24834003261792003115737966543e-1}},
    {{3.7037037037037037037037037037e-2, 0.0, 0.0, 1.70828608729473871279604482173e-1,
      1.25467687566822425016691814123e-1}},
    {{3.7109375e-2, 0.0, 0.0, 1.70252211019544039314978060272e-1,
      6.02165389804559606850219397283e-2, -1.7578125e-2}},
    {{3.70920001185047927108779319836e-2, 0.0, 0.0, 1.70383925712239993810214054705e-1,
      1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2,
      8.27378916381402288758473766002e-3}},
    {{6.24110958716075717114429577812e-1, 0.0, 0.0, -3.36089262944694129406857109825,
      -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1,
      2.01540675504778934086186788979e1, -4.34898841810699588477366255144e1}},
    {{4.77662536438264365890433908527e-1, 0.0, 0.0, -2.48811461997166764192642586468,
      -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1,
      1.52792336328824235832596922938e1, -3.32882109689848629194453265587e1,
      -2.03312017085086261358222928593e-2}},
    {{-9.3714243008598732571704021658e-1, 0.0, 0.0, 5.18637242884406370830023853209,
      1.09143734899672957818500254654, -8.14978701074692612513997267357,
      -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
      2.49360555267965238987089396762, -3.0467644718982195003823669022}},
    {{2.27331014751653820792359768449, 0.0, 0.0, -1.05344954667372501984066689879e1,
      -2.00087205822486249909675718444, -1.79589318631187989172765950534e1,
      2.79488845294199600508499808837e1, -2.85899827713502369474065508674,
      -8.87285693353062954433549289258, 1.23605671757943030647266201528e1,
      6.43392746015763530355970484046e-1}},
    {{5.42937341165687622380535766363e-2, 0.0, 0.0, 0.0, 0.0, 4.45031289275240888144113950566,
      1.89151789931450038304281599044, -5.8012039600105847814672114227,
      3.1116436695781989440891606237e-1, -1.52160949662516078556178806805e-1,
      2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2}},
    {{5.61675022830479523392909219681e-2, 0.0, 0.0, 0.0, 0.0, 0.0,
      2.53500210216624811088794765333e-1, -2.46239037470802489917441475441e-1,
      -1.24191423263816360469010140626e-1, 1.5329179827876569731206322685e-1,
      8.20105229563468988491666602057e-3, 7.56789766054569976138603589584e-3, -8.298e-3}},
    {{3.18346481635021405060768473261e-2, 0.0, 0.0, 0.0, 0.0, 2.83009096723667755288322961402e-2,
      5.35419883074385676223797384372e-2, -5.49237485713909884646569340306e-2, 0.0, 0.0,
      -1.08347328697249322858509316994e-4, 3.82571090835658412954920192323e-4,
      -3.40465008687404560802977114492e-4, 1.41312443674632500278074618366e-1}},
    {{-4.28896301583791923408573538692e-1, 0.0, 0.0, 0.0, 0.0, -4.69762141536116384314449447206,
      7.68342119606259904184240953878, 4.06898981839711007970213554331,
      3.56727187455281109270669543021e-1, 0.0, 0.0, 0.0, -1.39902416515901462129418009734e-3,
      2.9475147891527723389556272149, -9.15095847217987001081870187138}},
};

// Fifth-order error weights (on stages 0..11) and the corrections that turn the solution weights
// into the third-order error weights (stages 0, 8 and 11).
constexpr double e5[12] = {0.1312004499419488073250102996e-1, 0.0, 0.0, 0.0, 0.0,
                           -0.1225156446376204440720569753e1, -0.4957589496572501915214079952,
                           0.1664377182454986536961530415e1, -0.3503288487499736816886487290,
                           0.3341791187130174790297318841, 0.8192320648511571246570742613e-1,
                           -0.2235530786388629525884427845e-1};
constexpr double bhh1 = 0.244094488188976377952755905512;
constexpr double bhh2 = 0.733846688281611857341361741547;
constexpr double bhh3 = 0.220588235294117647058823529412e-1;

// Weights of the four highest coefficients of the continuous extension, on stages 0..15.
constexpr double d[4][16] = {
    {-0.84289382761090128651353491142e1, 0.0, 0.0, 0.0, 0.0, 0.56671495351937776962531783590,
     -0.30689499459498916912797304727e1, 0.23846676565120698287728149680e1,
     0.21170345824450282767155149946e1, -0.87139158377797299206789907490,
     0.22404374302607882758541771650e1, 0.63157877876946881815570249290,
     -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e2,
     -0.91946323924783554000451984436e1, -0.44360363875948939664310572000e1},
    {0.10427508642579134603413151009e2, 0.0, 0.0, 0.0, 0.0, 0.24228349177525818288430175319e3,
     0.16520045171727028198505394887e3, -0.37454675472269020279518312152e3,
     -0.22113666853125306036270938578e2, 0.77334326684722638389603898808e1,
     -0.30674084731089398182061213626e2, -0.93321305264302278729567221706e1,
     0.15697238121770843886131091075e2, -0.31139403219565177677282850411e2,
     -0.93529243588444783865713862664e1, 0.35816841486394083752465898540e2},
    {0.19985053242002433820987653617e2, 0.0, 0.0, 0.0, 0.0, -0.38703730874935176555105901742e3,
     -0.18917813819516756882830838328e3, 0.52780815920542364900561016686e3,
     -0.11573902539959630126141871134e2, 0.68812326946963000169666922661e1,
     -0.10006050966910838403183860980e1, 0.77771377980534432092869265740,
     -0.27782057523535084065932004339e1, -0.60196695231264120758267380846e2,
     0.84320405506677161018159903784e2, 0.11992291136182789328035130030e2},
    {-0.25693933462703749003312586129e2, 0.0, 0.0, 0.0, 0.0, -0.15418974869023643374053993627e3,
     -0.23152937917604549567536039109e3, 0.35763911791061412378285349910e3,
     0.93405324183624310003907691704e2, -0.37458323136451633156875139351e2,
     0.10409964950896230045147246184e3, 0.29840293426660503123344363579e2,
     -0.43533456590011143754432175058e2, 0.96324553959188282948394950600e2,
     -0.39177261675615439165231486172e2, -0.14972683625798562581422125276e3},
};

}  // namespace dop853

struct Dop853Step {
    State y1;          // eighth-order solution
    State f1;          // f(y1)
    double error;      // blended scaled error estimate (accept when <= 1)
    State k[13];       // stages 0..11 and f(y1), kept for the continuous extension
};

// State on the step's weighted sum: y0 + h * sum_j row.w[j] k[j], j < n.
inline State dop853_combine(const State& y0, double h, const dop853::Row& row, const State* k,
                            int n) {
    State acc = row.w[0] * k[0];
    for (int j = 1; j < n; ++j)
        if (row.w[j] != 0.0) acc += row.w[j] * k[j];
    return y0 + h * acc;
}

template <class F>
Dop853Step dop853_step(const F& f, double t, const State& y0, const State& f0, double h,
                       double rtol, double atol) {
    using namespace dop853;
    Dop853Step out;
    out.k[0] = f0;
    for (int i = 1; i < stages; ++i) out.k[i] = f(t + c[i] * h, dop853_combine(y0, h, a[i], out.k, i));
    out.y1 = dop853_combine(y0, h, a[12], out.k, stages);
    out.f1 = f(t + h, out.y1);
    out.k[12] = out.f1;

    // Error: err5 = sum e5_j k_j; err3 = sum (b_j - bhat_j) k_j with b - bhat nonzero where the
    // solution weights differ from the third-order ones.
    State err5 = e5[0] * out.k[0];
    for (int j = 5; j < stages; ++j) err5 += e5[j] * out.k[j];
    State err3 = dop853_combine(State::Zero(), 1.0, a[12], out.k, stages);
    err3 -= bhh1 * out.k[0] + bhh2 * out.k[8] + bhh3 * out.k[11];
    double s5 = 0.0, s3 = 0.0;
    for (int i = 0; i < 6; ++i) {
        const double scale = atol + rtol * std::max(std::abs(y0[i]), std::abs(out.y1[i]));
        const double r5 = err5[i] / scale, r3 = err3[i] / scale;
        s5 += r5 * r5;
        s3 += r3 * r3;
    }
    const double denominator = s5 + 0.01 * s3;
    out.error = denominator > 0.0 ? std::abs(h) * s5 / std::sqrt(denominator * 6.0) : 0.0;
    return out;
}

// Seventh-order continuous extension of a DOP853 step from y0 over h.
struct Dop853Dense {
    State y0;
    State coef[7];
    State at(double theta) const {
        const double s = 1.0 - theta;
        State v = coef[6];
        v = coef[5] + theta * v;
        v = coef[4] + s * v;
        v = coef[3] + theta * v;
        v = coef[2] + s * v;
        v = coef[1] + theta * v;
        v = coef[0] + s * v;
        return y0 + theta * v;
    }
    // Component i of at(theta), the same operations: event functions of one coordinate.
    double component(double theta, int i) const {
        const double s = 1.0 - theta;
        double v = coef[6][i];
        v = coef[5][i] + theta * v;
        v = coef[4][i] + s * v;
        v = coef[3][i] + theta * v;
        v = coef[2][i] + s * v;
        v = coef[1][i] + theta * v;
        v = coef[0][i] + s * v;
        return y0[i] + theta * v;
    }
    // component(theta, i), the same operations and bits, with its derivative d/dtheta beside it
    // (the product rule through the same nesting): Newton steps for event roots.
    double component_slope(double theta, int i, double& slope) const {
        const double s = 1.0 - theta;
        double v = coef[6][i], dv = 0.0;
        dv = v + theta * dv;
        v = coef[5][i] + theta * v;
        dv = s * dv - v;
        v = coef[4][i] + s * v;
        dv = v + theta * dv;
        v = coef[3][i] + theta * v;
        dv = s * dv - v;
        v = coef[2][i] + s * v;
        dv = v + theta * dv;
        v = coef[1][i] + theta * v;
        dv = s * dv - v;
        v = coef[0][i] + s * v;
        slope = v + theta * dv;
        return y0[i] + theta * v;
    }
};

template <class F>
Dop853Dense dop853_dense(const F& f, double t, const State& y0, double h, const Dop853Step& step) {
    using namespace dop853;
    State k[16];
    for (int j = 0; j < 13; ++j) k[j] = step.k[j];
    for (int i = 13; i < 16; ++i) k[i] = f(t + c[i] * h, dop853_combine(y0, h, a[i], k, i));
    Dop853Dense out;
    out.y0 = y0;
    const State dy = step.y1 - y0;
    out.coef[0] = dy;
    out.coef[1] = h * k[0] - dy;
    out.coef[2] = 2.0 * dy - h * (step.f1 + k[0]);
    for (int r = 0; r < 4; ++r) {
        State acc = d[r][0] * k[0];
        for (int j = 5; j < 16; ++j) acc += d[r][j] * k[j];
        out.coef[3 + r] = h * acc;
    }
    return out;
}

}  // namespace spinflight
