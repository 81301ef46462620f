#include "triax/fit/thermal_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "triax/noise/noise_fit.hpp"

namespace triax {
namespace {

constexpr int kMaxOrder = 3;

// The still samples of one time bin: their count, mean temperature, and per sensor the mean
// reading and the variance within the bin.
struct Bin {
  std::size_t begin = 0, end = 0;  // samples
  double t_s = 0.0;                // mid time
  double temperature = 0.0;
  std::size_t n = 0;
  PerSensor<Eigen::Vector3d> mean;
  PerSensor<Eigen::Vector3d> variance;
  int interval = 0;
};

std::vector<Bin> make_bins(const io::Recording& rec, const std::vector<StaticInterval>& intervals,
                           std::size_t per_bin) {
  std::vector<Bin> bins;
  for (std::size_t iv = 0; iv < intervals.size(); ++iv) {
    const auto [begin, end] = std::pair(intervals[iv].begin, intervals[iv].end);
    const std::size_t count = (end - begin) / per_bin;
    for (std::size_t k = 0; k < std::max<std::size_t>(count, 1); ++k) {
      Bin bin;
      bin.begin = begin + k * per_bin;
      // The remainder joins the last bin.
      bin.end = k + 1 >= count ? end : bin.begin + per_bin;
      bin.interval = static_cast<int>(iv);
      double sum_t = 0.0;
      std::size_t finite = 0;
      for (std::size_t i = bin.begin; i < bin.end; ++i) {
        if (std::isfinite(rec.temperature[i])) {
          sum_t += rec.temperature[i];
          ++finite;
        }
      }
      // A bin of a handful of samples says nothing of the noise.
      if (finite < 2 || bin.end - bin.begin < 4) continue;
      bin.temperature = sum_t / static_cast<double>(finite);
      bin.n = bin.end - bin.begin;
      bin.t_s = 0.5 * (rec.time_s(bin.begin) + rec.time_s(bin.end - 1));
      for (Sensor s : kAllSensors) {
        if (!rec.has(s)) continue;
        const auto part = rec[s].middleCols(static_cast<Eigen::Index>(bin.begin), static_cast<Eigen::Index>(bin.n));
        const Eigen::Vector3d mean = part.rowwise().mean();
        bin.mean[s] = mean;
        bin.variance[s] = (part.colwise() - mean).rowwise().squaredNorm() / static_cast<double>(bin.n - 1);
      }
      bins.push_back(bin);
    }
  }
  return bins;
}

double median(std::vector<double> v) {
  const std::size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// A weighted polynomial fit of one axis in u = (T - T_ref) / scale.
struct AxisFit {
  Eigen::VectorXd a;         // coefficients in u
  Eigen::MatrixXd cov;       // their covariance, white noise
  Eigen::VectorXd residual;  // per bin, input units
  double chi2 = 0.0;
  int dof = 0;
};

AxisFit fit_axis(const Eigen::VectorXd& u, const Eigen::VectorXd& y, const Eigen::VectorXd& w, int order) {
  const Eigen::Index n = u.size();
  Eigen::MatrixXd V(n, order + 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    double p = 1.0;
    for (int k = 0; k <= order; ++k, p *= u[i]) V(i, k) = p;
  }
  const Eigen::VectorXd sw = w.cwiseSqrt();
  const Eigen::MatrixXd Vw = sw.asDiagonal() * V;
  // QR: u in [-1, 1] keeps a cubic's normal equations well conditioned, and QR more so.
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Vw);
  AxisFit fit;
  fit.a = qr.solve(sw.cwiseProduct(y));
  const Eigen::MatrixXd R = qr.matrixR().topLeftCorner(order + 1, order + 1).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(order + 1, order + 1));
  const Eigen::MatrixXd P = qr.colsPermutation();
  fit.cov = P * (Rinv * Rinv.transpose()) * P.transpose();
  fit.residual = y - V * fit.a;
  fit.chi2 = fit.residual.cwiseProduct(w).dot(fit.residual);
  fit.dof = static_cast<int>(n) - order - 1;
  return fit;
}

// (1 + rho) / (1 - rho) for the lag-one correlation rho of the weighted residuals of
// consecutive bins of one interval, where rho is beyond what chance gives white noise.
double correlation_factor(const AxisFit& fit, const Eigen::VectorXd& w, const std::vector<Bin>& bins) {
  double num = 0.0, den = 0.0;
  const auto n = static_cast<std::size_t>(fit.residual.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double r = fit.residual[static_cast<Eigen::Index>(i)] * std::sqrt(w[static_cast<Eigen::Index>(i)]);
    den += r * r;
    if (i + 1 < n && bins[i + 1].interval == bins[i].interval) {
      num += r * fit.residual[static_cast<Eigen::Index>(i + 1)] * std::sqrt(w[static_cast<Eigen::Index>(i + 1)]);
    }
  }
  if (!(den > 0)) return 1.0;
  const double rho = std::min(0.95, num / den);
  if (rho < 2.0 / std::sqrt(static_cast<double>(n))) return 1.0;
  return (1 + rho) / (1 - rho);
}

// What a fit's errors are multiplied by (in variance): the reduced chi-square where over 1,
// and the residuals' correlation.
double inflation(const AxisFit& fit, const Eigen::VectorXd& w, const std::vector<Bin>& bins) {
  const double reduced = fit.dof > 0 ? fit.chi2 / fit.dof : 1.0;
  return std::max(1.0, reduced) * correlation_factor(fit, w, bins);
}

const char* order_name(int order) {
  static const char* names[] = {"a constant", "a line", "a quadratic", "a cubic"};
  return names[order];
}

// The temperature's trend at each bin (deg C per s), over the bins within a minute each side.
std::vector<double> temperature_slopes(const std::vector<Bin>& bins) {
  std::vector<double> slope(bins.size(), 0.0);
  for (std::size_t i = 0; i < bins.size(); ++i) {
    std::size_t lo = i, hi = i;
    while (lo > 0 && bins[i].t_s - bins[lo - 1].t_s <= 60.0) --lo;
    while (hi + 1 < bins.size() && bins[hi + 1].t_s - bins[i].t_s <= 60.0) ++hi;
    if (bins[hi].t_s > bins[lo].t_s) {
      slope[i] = (bins[hi].temperature - bins[lo].temperature) / (bins[hi].t_s - bins[lo].t_s);
    }
  }
  return slope;
}

// The largest angle (deg) between a bin's mean accelerometer reading and the median one of its
// still interval: a still device's drift moves it by a few degrees at most, a moving one's by tens.
double accelerometer_wander_deg(const std::vector<Bin>& bins) {
  double worst = 0.0;
  for (std::size_t first = 0; first < bins.size();) {
    std::size_t last = first;
    while (last < bins.size() && bins[last].interval == bins[first].interval) ++last;
    Eigen::Vector3d reference;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> v;
      for (std::size_t i = first; i < last; ++i) v.push_back(bins[i].mean[Sensor::accelerometer][axis]);
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      reference[axis] = v[v.size() / 2];
    }
    for (std::size_t i = first; i < last; ++i) {
      const Eigen::Vector3d& m = bins[i].mean[Sensor::accelerometer];
      worst = std::max(worst, std::atan2(m.cross(reference).norm(), m.dot(reference)) * 180.0 / 3.14159265358979323846);
    }
    first = last;
  }
  return worst;
}

std::string format_vector(const Eigen::Vector3d& v) { return fmt::format("{:.3g} {:.3g} {:.3g}", v[0], v[1], v[2]); }

// A reading that steps across a movement, by more than noise and the drift beside it explain,
// means the device was turned or shifted: its constant changed under the fit.
std::optional<std::string> orientation_step(const std::vector<Bin>& bins, Sensor s, const Eigen::Vector3d& sigma2) {
  for (std::size_t i = 1; i < bins.size(); ++i) {
    if (bins[i].interval == bins[i - 1].interval) continue;
    const Bin& a = bins[i - 1];
    const Bin& b = bins[i];
    // The drift rate before the gap, from the bin a minute earlier in the same interval.
    Eigen::Vector3d drift = Eigen::Vector3d::Zero();
    for (std::size_t j = i - 1; j-- > 0 && bins[j].interval == a.interval;) {
      if (a.t_s - bins[j].t_s >= 60.0 || j == 0 || bins[j - 1].interval != a.interval) {
        if (a.t_s > bins[j].t_s) drift = (a.mean[s] - bins[j].mean[s]).cwiseAbs() / (a.t_s - bins[j].t_s);
        break;
      }
    }
    const Eigen::Vector3d noise = (sigma2 / static_cast<double>(a.n) + sigma2 / static_cast<double>(b.n)).cwiseSqrt();
    const Eigen::Vector3d step = (b.mean[s] - a.mean[s]).cwiseAbs();
    const Eigen::Vector3d allowed = 8.0 * noise + 2.0 * drift * (b.t_s - a.t_s);
    if ((step.array() > allowed.array()).any()) {
      return fmt::format(
          "the {} stepped by {} across the movement at {:.1f} s (more than the {} that noise and drift explain): "
          "the device was turned or shifted; a thermal recording lies still in one orientation throughout",
          to_string(s), format_vector(b.mean[s] - a.mean[s]), 0.5 * (a.t_s + b.t_s), format_vector(allowed));
    }
  }
  return std::nullopt;
}

}  // namespace

Status ThermalOptions::validate() const {
  if (order < 0 || order > kMaxOrder) {
    return invalid_option("ThermalOptions::order", std::to_string(order), "0 (auto), 1, 2 or 3");
  }
  if (reference_temperature && !std::isfinite(*reference_temperature)) {
    return invalid_option("ThermalOptions::reference_temperature", fmt::format("{}", *reference_temperature),
                          "a finite temperature in deg C");
  }
  if (!(min_span_c > 0) || !(bin_s > 0) || !(hysteresis_min_overlap_c > 0)) {
    return Error{"thermal options: span, bin and overlap must be > 0"};
  }
  if (!(model_test_level > 0 && model_test_level < 1)) return Error{"thermal model test level: expected in (0, 1)"};
  return still.validate();
}

Expected<ThermalFit> fit_thermal(const io::Recording& rec, const std::vector<Sensor>& sensors,
                                 const ThermalOptions& options) {
  if (auto s = options.validate(); !s) return s.error();
  if (sensors.empty()) return Error{"thermal calibration: no sensor asked for"};
  const std::size_t n = rec.size();
  if (rec.temperature.size() != n || n == 0) {
    return (Message{} << rec.path
                      << ": found no temperature column, expected one named temp, temperature, temp_c or imu_temp "
                         "(or given with "
                      << mention("LoadOptions::columns", "temp=N")
                      << "): a thermal calibration fits the bias against the sensor's temperature")
        .error(ErrorCode::bad_input);
  }
  for (Sensor s : sensors) {
    if (!rec.has(s)) return Error{fmt::format("{}: the recording has no {}", rec.path, to_string(s))};
  }
  // A sensor's temperature in deg C lies well inside this; kelvin, Fahrenheit or raw counts do not.
  constexpr double kColdest = -100.0, kHottest = 200.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double T = rec.temperature[i];
    if (std::isfinite(T) && (T < kColdest || T > kHottest)) {
      return Error{fmt::format(
          "{}: sample {} (at {:.3f} s) has a temperature of {:g}, expected deg C within {:g} to {:g}: convert it first "
          "(kelvin - 273.15; a raw count by the sensor's datasheet)",
          rec.path, i + 1, rec.time_s(i), T, kColdest, kHottest)};
    }
  }
  if (!(rec.rate_hz > 0)) return io::no_sample_rate(rec.path);

  // 1. The still samples: movement is left out.
  std::vector<StaticInterval> intervals;
  if (rec.has(Sensor::accelerometer) || rec.has(Sensor::gyroscope)) {
    StaticOptions still = options.still;
    still.use_gyro = rec.has(Sensor::gyroscope);
    auto detection = detect_static(rec, still);
    if (!detection) return detection.error();
    intervals = std::move(detection->intervals);
  } else {
    intervals.push_back({0, n, {}});  // a magnetometer alone: nothing tells movement
  }
  ThermalFit result;
  for (const auto& iv : intervals) result.still_samples += iv.size();
  result.moving_samples = n - result.still_samples;
  result.intervals = intervals.size();
  if (intervals.empty()) {
    return Error{fmt::format(
        "{}: the device moved throughout (no still interval of {} s): a thermal calibration needs it lying still "
        "while it warms up or cools down",
        rec.path, options.still.min_static_s)};
  }
  const auto per_bin = static_cast<std::size_t>(std::max(4.0, std::round(options.bin_s * rec.rate_hz)));
  std::vector<Bin> bins = make_bins(rec, intervals, per_bin);
  if (bins.size() < static_cast<std::size_t>(4 * (kMaxOrder + 1))) {
    return Error{fmt::format(
        "{}: {} still bins of {} s with a temperature ({} still samples of {}, {:.0f} s recorded), expected at least "
        "{}: record longer, still, while the temperature changes",
        rec.path, bins.size(), options.bin_s, result.still_samples, n, rec.time_s(n - 1), 4 * (kMaxOrder + 1))};
  }
  // The still detection's noise level comes from the quietest tenth of the recording: where all
  // of it moved, that is the motion's own level, and gravity's direction tells.
  if (rec.has(Sensor::accelerometer)) {
    const double wander = accelerometer_wander_deg(bins);
    if (wander > 15.0) {
      return Error{fmt::format(
          "{}: the device moved throughout (gravity's direction wanders by {:.0f} deg within the quietest "
          "stretches): a thermal calibration needs it lying still, in one orientation, while it warms up or cools "
          "down",
          rec.path, wander)};
    }
  }
  const auto [lo, hi] = std::minmax_element(bins.begin(), bins.end(),
                                            [](const Bin& a, const Bin& b) { return a.temperature < b.temperature; });
  result.T_min = lo->temperature;
  result.T_max = hi->temperature;
  const double still_share = static_cast<double>(result.still_samples) / static_cast<double>(n);
  if (result.T_max - result.T_min < options.min_span_c) {
    return Error{fmt::format(
        "{}: the still samples span {:.2f} deg C ({:.2f} to {:.2f}; {:.0f} % of the recording still), expected at "
        "least {:g} deg C: record from cold (after a while in a fridge) while the device warms up, or through a "
        "cool-down",
        rec.path, result.T_max - result.T_min, result.T_min, result.T_max, 100 * still_share, options.min_span_c)};
  }
  const double T_ref = options.reference_temperature.value_or(0.5 * (result.T_min + result.T_max));
  const double scale = 0.5 * (result.T_max - result.T_min);
  const auto nb = static_cast<Eigen::Index>(bins.size());
  Eigen::VectorXd u(nb);
  for (Eigen::Index i = 0; i < nb; ++i) u[i] = (bins[static_cast<std::size_t>(i)].temperature - T_ref) / scale;
  const std::vector<double> slope = temperature_slopes(bins);

  for (Sensor s : sensors) {
    // 2. The white-noise variance per axis: the median within the bins.
    Eigen::Vector3d sigma2;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> v;
      v.reserve(bins.size());
      for (const Bin& b : bins) v.push_back(b.variance[s][axis]);
      sigma2[axis] = median(std::move(v));
      if (!(sigma2[axis] > 0)) {
        return Error{fmt::format(
            "{}: the {}'s axis {} does not vary within {} s at all (a constant or saturated reading): nothing to "
            "fit its noise from",
            rec.path, to_string(s), "xyz"[axis], options.bin_s)};
      }
    }
    if (s != Sensor::gyroscope) {
      if (auto step = orientation_step(bins, s, sigma2)) return Error{fmt::format("{}: {}", rec.path, *step)};
    }
    ThermalCalibration cal;
    cal.sensor = s;
    cal.T_ref = T_ref;
    cal.T_min = result.T_min;
    cal.T_max = result.T_max;
    cal.constant_is_bias = s == Sensor::gyroscope;
    cal.samples = result.still_samples;
    cal.left_out = result.moving_samples;

    // 3. Every order per axis, and the choice.
    std::array<std::array<AxisFit, kMaxOrder + 1>, 3> fits;
    std::array<Eigen::VectorXd, 3> weights;
    int chosen = options.order;
    std::string reason = options.order > 0 ? "asked for" : "";
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::VectorXd y(nb), w(nb);
      for (Eigen::Index i = 0; i < nb; ++i) {
        const Bin& b = bins[static_cast<std::size_t>(i)];
        y[i] = b.mean[s][axis];
        w[i] = static_cast<double>(b.n) / sigma2[axis];
      }
      weights[static_cast<std::size_t>(axis)] = w;
      for (int k = 1; k <= kMaxOrder; ++k)
        fits[static_cast<std::size_t>(axis)][static_cast<std::size_t>(k)] = fit_axis(u, y, w, k);
    }
    if (options.order == 0) {
      chosen = 1;
      for (int axis = 0; axis < 3; ++axis) {
        const auto& f = fits[static_cast<std::size_t>(axis)];
        const double s2 = inflation(f[kMaxOrder], weights[static_cast<std::size_t>(axis)], bins);
        // The lowest order no higher order beats; the test that beat the one below it, its reason.
        std::string beat;
        for (int k = 1; k <= kMaxOrder; ++k) {
          bool beaten = false;
          for (int j = k + 1; j <= kMaxOrder && !beaten; ++j) {
            const double T = (f[static_cast<std::size_t>(k)].chi2 - f[static_cast<std::size_t>(j)].chi2) / s2;
            const double critical = chi_square_quantile(1 - options.model_test_level, j - k);
            beaten = T > critical;
            if (beaten) {
              beat = fmt::format(
                  "on axis {}, {} lowers the chi-square by {:.3g} over {}, more than the {:.3g} of chance at the "
                  "{:g} level",
                  "xyz"[axis], order_name(j), T, order_name(k), critical, options.model_test_level);
            }
          }
          if (!beaten) {
            if (k > chosen) {
              chosen = k;
              reason = fmt::format("{}, and no higher order beats {}", beat, order_name(k));
            }
            break;
          }
        }
      }
      if (chosen == 1) {
        reason = fmt::format("no higher order lowers the chi-square of any axis beyond chance at the {:g} level",
                             options.model_test_level);
      }
    }
    cal.order = chosen;
    cal.order_reason = reason;

    // 4. The chosen fit, in deg C, with its honest covariance.
    double worst_inflation = 1.0;
    Eigen::VectorXd to_c(chosen + 1);
    for (int k = 0; k <= chosen; ++k) to_c[k] = std::pow(scale, -k);
    for (int axis = 0; axis < 3; ++axis) {
      const auto a = static_cast<std::size_t>(axis);
      const AxisFit& f = fits[a][static_cast<std::size_t>(chosen)];
      const double factor = inflation(f, weights[a], bins);
      worst_inflation = std::max(worst_inflation, factor);
      const Eigen::VectorXd c = f.a.cwiseProduct(to_c);
      const Eigen::MatrixXd cov = to_c.asDiagonal() * (factor * f.cov) * to_c.asDiagonal();
      cal.coefficients[a].assign(c.data(), c.data() + c.size());
      cal.covariance[a] = cov;
      cal.coefficients_std[a].clear();
      for (int k = 0; k <= chosen; ++k) cal.coefficients_std[a].push_back(std::sqrt(cov(k, k)));
      cal.residual_rms[axis] = std::sqrt(f.residual.squaredNorm() / static_cast<double>(nb));
    }
    cal.noise_inflation = std::sqrt(worst_inflation);

    // 5. Warm-up against cool-down, where both span enough of the same range.
    std::vector<std::size_t> phase[2];
    for (std::size_t i = 0; i < bins.size(); ++i) {
      if (std::abs(slope[i]) * 60.0 < 0.05) continue;  // under 0.05 deg C a minute: neither
      phase[slope[i] > 0 ? 0 : 1].push_back(i);
    }
    auto range = [&](const std::vector<std::size_t>& idx) {
      double a = bins[idx.front()].temperature, b = a;
      for (std::size_t i : idx) {
        a = std::min(a, bins[i].temperature);
        b = std::max(b, bins[i].temperature);
      }
      return std::pair(a, b);
    };
    const auto enough = static_cast<std::size_t>(4 * (chosen + 1));
    if (phase[0].size() >= enough && phase[1].size() >= enough) {
      const auto [w_lo, w_hi] = range(phase[0]);
      const auto [c_lo, c_hi] = range(phase[1]);
      const double o_lo = std::max(w_lo, c_lo), o_hi = std::min(w_hi, c_hi);
      if (o_hi - o_lo >= options.hysteresis_min_overlap_c) {
        Eigen::Vector3d worst = Eigen::Vector3d::Zero(), worst_std = Eigen::Vector3d::Zero();
        double worst_T = o_lo, worst_sigmas = 0.0;
        for (int axis = 0; axis < 3; ++axis) {
          std::array<AxisFit, 2> part;
          for (int p = 0; p < 2; ++p) {
            const auto m = static_cast<Eigen::Index>(phase[p].size());
            Eigen::VectorXd pu(m), py(m), pw(m);
            std::vector<Bin> phase_bins;  // the phase's own, for the correlation of neighbours
            for (Eigen::Index i = 0; i < m; ++i) {
              const std::size_t b = phase[p][static_cast<std::size_t>(i)];
              pu[i] = u[static_cast<Eigen::Index>(b)];
              py[i] = bins[b].mean[s][axis];
              pw[i] = weights[static_cast<std::size_t>(axis)][static_cast<Eigen::Index>(b)];
              phase_bins.push_back(bins[b]);
            }
            part[static_cast<std::size_t>(p)] = fit_axis(pu, py, pw, chosen);
            part[static_cast<std::size_t>(p)].cov *= inflation(part[static_cast<std::size_t>(p)], pw, phase_bins);
          }
          for (int g = 0; g <= 50; ++g) {
            const double T = o_lo + (o_hi - o_lo) * g / 50.0;
            Eigen::VectorXd basis(chosen + 1);
            double p = 1.0;
            for (int k = 0; k <= chosen; ++k, p *= (T - T_ref) / scale) basis[k] = p;
            const double d = basis.dot(part[0].a - part[1].a);
            const double sd = std::sqrt(basis.dot((part[0].cov + part[1].cov) * basis));
            if (std::abs(d) > worst[axis]) {
              worst[axis] = std::abs(d);
              worst_std[axis] = sd;
              if (sd > 0 && std::abs(d) / sd > worst_sigmas) {
                worst_sigmas = std::abs(d) / sd;
                worst_T = T;
              }
            }
          }
        }
        cal.hysteresis = worst;
        cal.hysteresis_std = worst_std;
        if (worst_sigmas > 4.0) {
          cal.warnings.push_back(fmt::format(
              "warm-up and cool-down differ by up to {} (axes x y z; {:.1f} sigma, near {:.1f} deg C): the bias lags "
              "the temperature sensor; the fit is their average",
              format_vector(worst), worst_sigmas, worst_T));
        }
      }
    }
    if (!cal.constant_is_bias) {
      cal.warnings.push_back(fmt::format(
          "the {}'s constant c0 holds {} in the recording's one orientation, not a bias: apply uses only the change "
          "with temperature, unless the same CAL.json has a static {} calibration",
          to_string(s), s == Sensor::accelerometer ? "gravity" : "the field", to_string(s)));
    }
    if (still_share < 0.5) {
      cal.warnings.push_back(fmt::format("{:.0f} % of the recording moved and was left out", 100 * (1 - still_share)));
    }
    result.sensors.push_back(std::move(cal));
  }
  return result;
}

}  // namespace triax
