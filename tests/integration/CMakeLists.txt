# The loop, sampler and simulated backend together: faults, allocations, the real clock.
rotrax_add_test(rotrax_integration_sim_faults_test SOURCES sim_faults_test.cpp LIBS rotrax::sim)
rotrax_add_test(rotrax_integration_no_allocation_test SOURCES no_allocation_test.cpp LIBS rotrax::sim rotrax_test_alloc_counter)
rotrax_add_test(rotrax_integration_real_clock_test SOURCES real_clock_test.cpp LIBS rotrax::sim)
