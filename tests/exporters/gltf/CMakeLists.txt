# tests of exporters/gltf (being written)
