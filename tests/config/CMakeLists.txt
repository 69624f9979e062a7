# Job files (src/config): every section, its keys, bounds and messages.
rotrax_add_test(rotrax_config_job_test SOURCES job_test.cpp LIBS rotrax::config)
