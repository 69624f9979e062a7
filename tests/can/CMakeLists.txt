# tests for can: rotrax_add_test(...) lines
