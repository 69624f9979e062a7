# tests for plan: rotrax_add_test(...) lines
