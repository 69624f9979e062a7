// The translation unit that builds the tests' precompiled header (tests/CMakeLists.txt,
// rotrax_test_pch): the headers come from target_precompile_headers, nothing is defined here.
