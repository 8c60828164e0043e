// Marks the shadow in a one-channel mask; overlapping triangles stay at 1, so the floor
// shader darkens each shadowed pixel exactly once.
out float f_shadow;

void main() {
    f_shadow = 1.0;
}
