//! A lenient STL reader for files whose facets include some of zero area, which MFiX reads
//! and polydem's geometry reader refuses: the same mesh (exactly coincident vertices shared,
//! ±0 one point, facets in file order), zero-area facets kept for [`super::clean`] to drop
//! and count. Used only after the geometry reader has refused a file for such a facet.

use std::collections::HashMap;

use polydem_core::MeshData;

/// The mesh of STL bytes (binary when the size is 84 + 50·n for the count n in the header,
/// else ASCII `solid … vertex x y z … endsolid`); the error says what is wrong.
pub fn read_lenient(bytes: &[u8]) -> Result<MeshData, String> {
    let binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        bytes.len() == 84 + 50 * n
    };
    let mut b = Builder::default();
    if binary {
        for rec in bytes[84..].chunks_exact(50) {
            let f = |k: usize| {
                let o = 12 + 4 * k;
                f64::from(f32::from_le_bytes([
                    rec[o],
                    rec[o + 1],
                    rec[o + 2],
                    rec[o + 3],
                ]))
            };
            b.push([0, 1, 2].map(|v| [f(3 * v), f(3 * v + 1), f(3 * v + 2)]))?;
        }
    } else {
        let text = std::str::from_utf8(bytes).map_err(|_| "neither binary nor text STL")?;
        if !text.trim_start().starts_with("solid") {
            return Err("not an STL file: no `solid` header and not of binary size".into());
        }
        let mut words = text.split_whitespace();
        let mut corners: Vec<[f64; 3]> = Vec::new();
        while let Some(w) = words.next() {
            if w != "vertex" {
                continue;
            }
            let mut p = [0.0; 3];
            for x in &mut p {
                let s = words.next().ok_or("a vertex is cut short")?;
                *x = s
                    .parse()
                    .map_err(|_| format!("`{s}` is not a vertex coordinate"))?;
            }
            corners.push(p);
            if corners.len() == 3 {
                b.push([corners[0], corners[1], corners[2]])?;
                corners.clear();
            }
        }
        if !corners.is_empty() {
            return Err("the last facet has fewer than three vertices".into());
        }
    }
    if b.mesh.triangles.is_empty() {
        return Err("the mesh has no triangles".into());
    }
    Ok(b.mesh)
}

#[derive(Default)]
struct Builder {
    mesh: MeshData,
    index: HashMap<[u64; 3], u32>,
}

impl Builder {
    fn push(&mut self, v: [[f64; 3]; 3]) -> Result<(), String> {
        if !v.iter().flatten().all(|x| x.is_finite()) {
            return Err(format!(
                "facet {} has a non-finite coordinate",
                self.mesh.triangles.len()
            ));
        }
        let mut t = [0u32; 3];
        for (k, p) in v.iter().enumerate() {
            let key = p.map(|x| (x + 0.0).to_bits());
            let next = self.mesh.vertices.len() as u32;
            let id = *self.index.entry(key).or_insert(next);
            if id == next {
                self.mesh.vertices.push(p.map(|x| x + 0.0));
            }
            t[k] = id;
        }
        self.mesh.triangles.push(t);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary_read_alike_with_zero_area_facets_kept() {
        let ascii = "solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n\
                     facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 2 0 0\n  endloop\n endfacet\nendsolid s\n";
        let a = read_lenient(ascii.as_bytes()).unwrap();
        assert_eq!(a.triangles, vec![[0, 1, 2], [0, 1, 3]]);
        let mut bin = vec![0u8; 80];
        bin.extend_from_slice(&2u32.to_le_bytes());
        for t in &a.triangles {
            bin.extend_from_slice(&[0u8; 12]);
            for &v in t {
                for x in a.vertices[v as usize] {
                    bin.extend_from_slice(&(x as f32).to_le_bytes());
                }
            }
            bin.extend_from_slice(&[0u8; 2]);
        }
        assert_eq!(read_lenient(&bin).unwrap(), a);
        assert!(read_lenient(b"hello").is_err());
        assert!(read_lenient(b"solid x\n vertex 0 0\n").is_err());
    }
}
