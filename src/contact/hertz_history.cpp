// The law is header-only for inlining into the pair loop; this unit checks
// that the header stands alone.
#include "contact/hertz_history.hpp"
