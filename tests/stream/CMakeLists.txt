# Tests for the target stream (issue 14).
rotrax_add_test(rotrax_stream_target_line_test SOURCES target_line_test.cpp)
rotrax_add_test(rotrax_stream_follow_test SOURCES follow_test.cpp LIBS rotrax::sim)
rotrax_add_test(rotrax_stream_splice_test SOURCES splice_test.cpp)
# White box: the Taylor data of the followed stream's stop path (src/stream/follower_jerk_stop.hpp).
rotrax_add_test(rotrax_stream_follower_path_test SOURCES follower_path_test.cpp)
