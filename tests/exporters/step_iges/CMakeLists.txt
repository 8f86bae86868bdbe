# tests of exporters/step_iges (being written)
