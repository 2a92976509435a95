// A shared library with no Galileo manifest. Its initializer aborts: the host must refuse it
// from its symbols without loading it (loading runs initializers).
#include <cstdlib>

[[maybe_unused]] static const bool kLoaded = (std::abort(), true);

extern "C" int some_unrelated_function() { return 42; }
