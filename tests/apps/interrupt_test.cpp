// Filled in by issue #24 work.
