# The application layer (one direction only: cli -> eval -> distributed, files, pictures):
#   files     sightline::files     the file formats: scene folders, mount files, experiments,
#                                  build options, points CSV, option text (poses, number lists)
#   pictures  sightline::pictures  top-down plots, rendered sensor views, contact sheets
#   viewer    sightline::viewer    the 3D viewer page (HTML, three.js inlined)
#   distributed sightline::distributed  MPI ranks as a communicator; edge weighting shared
#   eval      sightline::eval      the experiment runner, its statistics, report and results
#   cli       the `sightline` executable (all CLI11 code) on sightline_cli, its commands as
#             functions for the tests
add_subdirectory(files)
add_subdirectory(pictures)
add_subdirectory(viewer)
add_subdirectory(distributed)
set(SIGHTLINE_WITH_MPI ${SIGHTLINE_WITH_MPI} PARENT_SCOPE)
add_subdirectory(eval)
add_subdirectory(cli)
