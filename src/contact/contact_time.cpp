#include "contact/contact_time.hpp"

#include <cmath>

namespace dragdem::contact {

double hertz_contact_time(double meff, double reff, double kn, double v) {
  const double xi = std::pow(5.0 * meff * v * v / (4.0 * kn * std::sqrt(reff)), 0.4);
  return 2.943 * xi / v;
}

}  // namespace dragdem::contact
