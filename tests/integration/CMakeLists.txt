# tests for integration: rotrax_add_test(...) lines
