# tests of exporters/mesh (being written)
