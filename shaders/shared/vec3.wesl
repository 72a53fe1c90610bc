// Vector helpers in glam's (and the CPU's `LaneVec3`'s) operation order, so the CPU
// and the GPU round alike where the compiler lets them.

// The f32 nearest 1/3, as the CPU's `1.0 / 3.0`.
const ONE_THIRD: f32 = 0.333333343267;

// `(a.x·b.x + a.y·b.y) + a.z·b.z`.
fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return (a.x * b.x) + (a.y * b.y) + (a.z * b.z);
}

// `(a.y·b.z − a.z·b.y, a.z·b.x − a.x·b.z, a.x·b.y − a.y·b.x)`.
fn cross3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y);
}

// `((a + b) + c)·(1/3)`: the mean of three vectors (a rest centroid, docs/model.md §5.1;
// a fragment's vertex sums, docs/model.md §2), as the CPU's `vertex_mean`.
fn mean3(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> vec3<f32> {
    return ((a + b) + c) * ONE_THIRD;
}
