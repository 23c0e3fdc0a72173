// The same inputs and seed give the same files and reports, whatever the thread count.

#include "cli_support.hpp"
