# sightline::distributed: the processes of an MPI job (Open MPI's C API) as a communicator with
# the few collectives sightline needs, and the work shared over them. Without MPI (not found, or
# SIGHTLINE_MPI=OFF) the same API runs as one process.
option(SIGHTLINE_MPI "Share eval and edge weighting among MPI ranks (when MPI is found)" ON)
if(SIGHTLINE_MPI)
  find_package(MPI COMPONENTS C)
endif()

sightline_add_library(distributed
  src/communicator.cpp
  src/shared_weighing.cpp
  src/shared_work.cpp
)
target_link_libraries(sightline_distributed PUBLIC sightline::planning PRIVATE sightline::geometry)
if(SIGHTLINE_MPI AND MPI_C_FOUND)
  target_link_libraries(sightline_distributed PRIVATE MPI::MPI_C)
  # The C API only: mpi.h in a C++ file would pull the deprecated C++ bindings.
  target_compile_definitions(sightline_distributed PRIVATE SIGHTLINE_HAVE_MPI=1 OMPI_SKIP_MPICXX=1
    MPICH_SKIP_MPICXX=1)
  message(STATUS "sightline: MPI ${MPI_C_VERSION} (sightline::distributed shares work among ranks)")
else()
  target_compile_definitions(sightline_distributed PRIVATE SIGHTLINE_HAVE_MPI=0)
  message(STATUS "sightline: without MPI (sightline::distributed runs one process)")
endif()
set(SIGHTLINE_WITH_MPI ${MPI_C_FOUND} PARENT_SCOPE)
