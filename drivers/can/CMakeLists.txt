# rotrax::can (placeholder until the CAN driver lands: issue 5)
add_library(rotrax_can INTERFACE)
add_library(rotrax::can ALIAS rotrax_can)
