//! Reading an export's GLB back: its JSON and binary chunks, an accessor's floats.

/// The JSON and binary chunks of a GLB.
pub fn glb_chunks(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    assert_eq!(&glb[..4], b"glTF");
    let chunk = |at: usize| {
        let len = u32::from_le_bytes(glb[at..at + 4].try_into().expect("4 bytes")) as usize;
        (&glb[at + 8..at + 8 + len], at + 8 + len)
    };
    let (json, next) = chunk(12);
    let (bin, _) = chunk(next);
    (
        serde_json::from_slice(json).expect("the JSON chunk parses"),
        bin.to_vec(),
    )
}

/// The f32 values of `accessor` (SCALAR or VEC3) of `doc`, read from its buffer `bin`.
pub fn accessor_f32s(
    doc: &serde_json::Value,
    bin: &[u8],
    accessor: &serde_json::Value,
) -> Vec<f32> {
    let view = &doc["bufferViews"][accessor["bufferView"].as_u64().expect("a view") as usize];
    let at = (view["byteOffset"].as_u64().unwrap_or(0)
        + accessor["byteOffset"].as_u64().unwrap_or(0)) as usize;
    let n = accessor["count"].as_u64().expect("a count") as usize
        * if accessor["type"] == "VEC3" { 3 } else { 1 };
    bin[at..at + 4 * n]
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")))
        .collect()
}
