# tests for control: rotrax_add_test(...) lines
