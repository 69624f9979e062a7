# Capped input reading (src/io).
rotrax_add_test(rotrax_io_input_test SOURCES input_test.cpp LIBS rotrax::core)
