#pragma once
// The duration of a Hertz contact, which sets the time step (DESIGN section 2).
namespace dragdem::contact {

// The Hertz contact duration of a head-on impact at speed v for effective
// mass m and effective radius R: t_c = 2.943 (5 m v^2 / (4 kn sqrt(R)))^(2/5) / v.
// (The Hertz integral gives 2.9432; 2.943 is what every time step of this
// project was chosen with, kept so that results stay bit for bit.)
double hertz_contact_time(double meff, double reff, double kn, double v);

}  // namespace dragdem::contact
