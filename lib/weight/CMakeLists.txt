# Weight models (kV, k1V + k2D, XXY, XYZ, random forest), their evaluation, and the results
# table read back for calibration.
fruitmesh_add_module(weight
  SOURCES
    src/calibration.cpp
    src/evaluation.cpp
    src/models.cpp
  PUBLIC fruitmesh::pipeline
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_ml)
