# CLI tests
rotrax_add_test(rotrax_app_text_io_test SOURCES text_io_test.cpp LIBS rotrax_text_io)
rotrax_add_test(rotrax_app_convert_test SOURCES convert_test.cpp)
add_dependencies(rotrax_app_convert_test rotrax)
