# A user's CMake project against an installed libnpgpe (install_test.py):
# find_package with the version file, the imported targets, shared and static.
cmake_minimum_required(VERSION 3.16)
project(npgpe_consumer C)

# The version file accepts 1.x only (SameMajorVersion).
find_package(npgpe 2.0 QUIET)
if(npgpe_FOUND)
  message(FATAL_ERROR "find_package(npgpe 2.0) accepted libnpgpe ${npgpe_VERSION}")
endif()
find_package(npgpe 1.0 REQUIRED)
message(STATUS "npgpe ${npgpe_VERSION} from ${npgpe_DIR}")

add_executable(consumer_shared ${CONSUMER_SOURCE})
# m: the programs' own use of libm (examples/lqr_ask_tell.c).
target_link_libraries(consumer_shared PRIVATE npgpe::npgpe m)
add_executable(consumer_static ${CONSUMER_SOURCE})
target_link_libraries(consumer_static PRIVATE npgpe::npgpe_static m)
