# tests for math: rotrax_add_test(...) lines
