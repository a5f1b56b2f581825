#pragma once
// The leader's real-time pricing rule (docs/model.md 2.2):
//   P(d, e) = α / (n·e + γ1) · d + β / (e + γ2),  a(e) = α/(n e + γ1), b(e) = β/(e + γ2).

#include <cstddef>

namespace smg {

/// Slope a and intercept b of the stage price P = a·d + b at one renewable level.
struct StageCoefficients {
  double a = 0;
  double b = 0;
};

struct PricingRule {
  double alpha = 0;   ///< α > 0
  double beta = 0;    ///< β > 0
  double gamma1 = 1;  ///< γ1 > 0
  double gamma2 = 1;  ///< γ2 > 0

  /// a(e) and b(e) for n users at renewable energy e.
  StageCoefficients coefficients(double e, std::size_t n) const {
    return {alpha / (static_cast<double>(n) * e + gamma1), beta / (e + gamma2)};
  }
  double price(double total_demand, double e, std::size_t n) const {
    const StageCoefficients c = coefficients(e, n);
    return c.a * total_demand + c.b;
  }

  /// Throws smg::Error (keys "pricing.alpha", …) unless every parameter is finite and > 0.
  void validate() const;
};

}  // namespace smg
