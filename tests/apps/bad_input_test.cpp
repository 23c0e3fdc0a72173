// The bad-input matrix through the CLI: every subcommand, every kind of bad file or value.

#include "cli_support.hpp"
