# Included by CTest after the discovered tests of each folder (tests/CMakeLists.txt): the
# timeouts (s) of the tests that need more than their executable's default. Set at about three
# times the longest time measured on the shared 2-core machine under a load of ~10 (2026-12-15,
# ctest -j2, CTestCostData.txt), then multiplied by BREAKSIM_TIMEOUT_SCALE. A name that is not in
# this folder is ignored.
set(breaksim_timeout_scale @BREAKSIM_TIMEOUT_SCALE@)
macro(breaksim_timeout seconds)
  math(EXPR breaksim_scaled "${seconds} * ${breaksim_timeout_scale}")
  set_tests_properties(${ARGN} PROPERTIES TIMEOUT ${breaksim_scaled})
endmacro()

breaksim_timeout(90 Fragmenter.ExtremeTargetT10SixtyPercent)
breaksim_timeout(60 HardCases.PileAtRestGainsNoEnergyInOneSecond HardCases.SpawnedSiblingsCreateNoEnergy)
breaksim_timeout(120 CliFragment.BadInputExitsTwoAndLeavesNoFolder CliDrop.BadInputExitsTwoAndWritesNothing
  CliModel.BadInputExitsTwo)
