# CLI tests
rotrax_add_test(rotrax_app_text_io_test SOURCES text_io_test.cpp LIBS rotrax_text_io)
