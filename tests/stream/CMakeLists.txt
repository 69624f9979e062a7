# Tests for the target stream (issue 14).
rotrax_add_test(rotrax_stream_target_line_test SOURCES target_line_test.cpp)
