# The episode recorder: MP4 per stream decoded back, signals.h5 read back with the HDF5 C API,
# annotations.json through aura-eval's reader, drops, a crash, an unwritable and a full disk.
find_package(HDF5 REQUIRED COMPONENTS C)
aura_add_test(test_record SOURCES test_recorder.cpp LIBRARIES aura_record aura_action aura_eval ${HDF5_C_LIBRARIES})
if(TARGET test_record)
  target_include_directories(test_record SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
endif()
