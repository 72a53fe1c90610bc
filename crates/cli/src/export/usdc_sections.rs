//! The structural sections of a crate file (TOKENS, STRINGS, FIELDS, FIELDSETS, PATHS,
//! SPECS), its table of contents and the patch of the bootstrap's offset to it, all
//! written after the values. The format compresses some of them: tokens and value reps
//! with LZ4 (as `TfFastCompression`: a chunk-count byte 0, then one LZ4 block) and
//! integer lists with `Usd_IntegerCompression` (deltas with 2-bit width codes, then
//! LZ4). Ours is the simplest valid encoding of each: one literal-only LZ4 block, every
//! delta 32 bits wide; the sections are small beside the points.

use std::io::{self, Seek, SeekFrom, Write};

use super::usdc_crate::{Crate, Node};

/// `data` as `TfFastCompression` writes it, in one literal-only LZ4 block.
pub fn fast_compress(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len() + data.len() / 255 + 3);
    out.push(0);
    let n = data.len();
    out.push((n.min(15) as u8) << 4);
    if n >= 15 {
        let mut rest = n - 15;
        while rest >= 255 {
            out.push(255);
            rest -= 255;
        }
        out.push(rest as u8);
    }
    out.extend_from_slice(data);
    out
}

/// `values` as `Usd_IntegerCompression` encodes 32-bit integers before compressing:
/// the common value (unused here, 0), 2-bit codes (3: a 32-bit delta; 0 for the
/// padding after the last), then each delta from the previous value.
pub fn encode_ints(values: &[i32]) -> Vec<u8> {
    let mut out = Vec::with_capacity(4 + values.len().div_ceil(4) + 4 * values.len());
    out.extend_from_slice(&0i32.to_le_bytes());
    for group in values.chunks(4) {
        out.push(((1u16 << (2 * group.len())) - 1) as u8);
    }
    let mut prev = 0i32;
    for &v in values {
        out.extend_from_slice(&v.wrapping_sub(prev).to_le_bytes());
        prev = v;
    }
    out
}

/// Writes one section at the crate's offset.
type WriteSection = fn(&mut Crate, &mut dyn Write) -> io::Result<()>;

impl Crate {
    /// Writes `values` integer-compressed, after their compressed size.
    fn put_ints(&mut self, w: &mut impl Write, values: &[i32]) -> io::Result<()> {
        let packed = fast_compress(&encode_ints(values));
        self.put(w, &(packed.len() as u64).to_le_bytes())?;
        self.put(w, &packed)
    }

    /// Writes the sections and the table of contents, then patches the bootstrap's
    /// offset to it; the file ends there.
    pub fn finish(&mut self, w: &mut (impl Write + Seek)) -> io::Result<()> {
        let mut toc: Vec<(&str, u64, u64)> = Vec::new();
        let sections: [(&str, WriteSection); 6] = [
            ("TOKENS", |c, w| c.write_tokens(w)),
            ("STRINGS", |c, w| c.write_strings(w)),
            ("FIELDS", |c, w| c.write_fields(w)),
            ("FIELDSETS", |c, w| c.write_fieldsets(w)),
            ("PATHS", |c, w| c.write_paths(w)),
            ("SPECS", |c, w| c.write_specs(w)),
        ];
        for (name, write) in sections {
            let start = self.pos;
            write(self, &mut *w)?;
            toc.push((name, start, self.pos - start));
        }
        let at = self.pos;
        self.put_u64(w, toc.len() as u64)?;
        for (name, start, size) in toc {
            let mut field = [0u8; 16];
            field[..name.len()].copy_from_slice(name.as_bytes());
            self.put(w, &field)?;
            self.put_u64(w, start)?;
            self.put_u64(w, size)?;
        }
        w.seek(SeekFrom::Start(16))?;
        w.write_all(&at.to_le_bytes())?;
        w.seek(SeekFrom::End(0))?;
        Ok(())
    }

    fn write_tokens(&mut self, mut w: &mut dyn Write) -> io::Result<()> {
        let mut text = Vec::new();
        for t in &self.tokens {
            text.extend_from_slice(t.as_bytes());
            text.push(0);
        }
        let packed = fast_compress(&text);
        self.put_u64(&mut w, self.tokens.len() as u64)?;
        self.put_u64(&mut w, text.len() as u64)?;
        self.put_u64(&mut w, packed.len() as u64)?;
        self.put(&mut w, &packed)
    }

    fn write_strings(&mut self, mut w: &mut dyn Write) -> io::Result<()> {
        let strings = std::mem::take(&mut self.strings);
        self.put_u64(&mut w, strings.len() as u64)?;
        let bytes: Vec<u8> = strings.iter().flat_map(|s| s.to_le_bytes()).collect();
        self.strings = strings;
        self.put(&mut w, &bytes)
    }

    fn write_fields(&mut self, mut w: &mut dyn Write) -> io::Result<()> {
        let names: Vec<i32> = self.fields.iter().map(|f| f.0 as i32).collect();
        let reps: Vec<u8> = self
            .fields
            .iter()
            .flat_map(|f| f.1.0.to_le_bytes())
            .collect();
        self.put_u64(&mut w, names.len() as u64)?;
        self.put_ints(&mut w, &names)?;
        let packed = fast_compress(&reps);
        self.put_u64(&mut w, packed.len() as u64)?;
        self.put(&mut w, &packed)
    }

    fn write_fieldsets(&mut self, mut w: &mut dyn Write) -> io::Result<()> {
        let sets: Vec<i32> = self.fieldsets.iter().map(|&f| f as i32).collect();
        self.put_u64(&mut w, sets.len() as u64)?;
        self.put_ints(&mut w, &sets)
    }

    fn write_paths(&mut self, mut w: &mut dyn Write) -> io::Result<()> {
        let mut rows = Vec::with_capacity(self.nodes.len());
        tree_rows(&self.nodes, 0, false, &mut rows);
        let col = |k: usize| rows.iter().map(|r: &[i32; 3]| r[k]).collect::<Vec<i32>>();
        let (paths, names, jumps) = (col(0), col(1), col(2));
        self.put_u64(&mut w, self.nodes.len() as u64)?;
        self.put_u64(&mut w, rows.len() as u64)?;
        self.put_ints(&mut w, &paths)?;
        self.put_ints(&mut w, &names)?;
        self.put_ints(&mut w, &jumps)
    }

    fn write_specs(&mut self, mut w: &mut dyn Write) -> io::Result<()> {
        let col = |k: usize| {
            self.specs
                .iter()
                .map(|s| [s.0, s.1, s.2][k] as i32)
                .collect::<Vec<i32>>()
        };
        let (paths, sets, kinds) = (col(0), col(1), col(2));
        self.put_u64(&mut w, self.specs.len() as u64)?;
        self.put_ints(&mut w, &paths)?;
        self.put_ints(&mut w, &sets)?;
        self.put_ints(&mut w, &kinds)
    }
}

/// The path tree in depth-first order, a row per node: its path index, its element's
/// token (negated for a property) and its jump: the distance to its next sibling when
/// it has children and a sibling, 0 when only a sibling follows, -1 when only
/// children, -2 for neither.
fn tree_rows(nodes: &[Node], at: u32, sibling: bool, rows: &mut Vec<[i32; 3]>) {
    let node = &nodes[at as usize];
    let row = rows.len();
    let name = match node.property {
        true => -(node.name as i32),
        false => node.name as i32,
    };
    rows.push([at as i32, name, 0]);
    let n = node.children.len();
    for (k, &c) in node.children.iter().enumerate() {
        tree_rows(nodes, c, k + 1 < n, rows);
    }
    rows[row][2] = match (n > 0, sibling) {
        (true, true) => (rows.len() - row) as i32,
        (true, false) => -1,
        (false, true) => 0,
        (false, false) => -2,
    };
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn lz4_literals_spell_their_length() {
        assert_eq!(fast_compress(b"abc"), [0, 0x30, b'a', b'b', b'c']);
        let long = vec![7u8; 15 + 255 + 4];
        let packed = fast_compress(&long);
        assert_eq!(packed[..4], [0, 0xf0, 255, 4]);
        assert_eq!(packed.len(), 4 + long.len());
    }

    #[test]
    fn integers_are_32_bit_deltas_with_padding_codes_0() {
        let got = encode_ints(&[5, 3, -1, 10, 2]);
        let mut want = vec![0, 0, 0, 0, 0xff, 0x03];
        for d in [5i32, -2, -4, 11, -8] {
            want.extend_from_slice(&d.to_le_bytes());
        }
        assert_eq!(got, want);
    }

    #[test]
    fn the_path_tree_jumps_over_a_subtree_to_the_next_sibling() {
        let mut c = Crate::new("a");
        let a = c.prim_path(super::super::usdc_crate::ROOT, "a");
        c.property_path(a, "p");
        let b = c.prim_path(a, "b");
        c.property_path(b, "q");
        c.prim_path(super::super::usdc_crate::ROOT, "z");
        let mut rows = Vec::new();
        tree_rows(&c.nodes, 0, false, &mut rows);
        let (ta, tp, tb, tq, tz) = (0, 1, 2, 3, 4);
        assert_eq!(
            rows,
            [
                [0, 0, -1],
                [1, ta, 4],
                [2, -tp, 0],
                [3, tb, -1],
                [4, -tq, -2],
                [5, tz, -2]
            ]
        );
    }
}
