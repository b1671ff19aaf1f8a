//! The GLB container: a 12-byte header, a JSON chunk and an optional BIN
//! chunk (glTF 2.0, section 4.4), split with every length checked.

use crate::error::ErrorKind;

const MAGIC: &[u8; 4] = b"glTF";
const JSON: u32 = 0x4E4F_534A;
const BIN: u32 = 0x004E_4942;

/// True when `bytes` start with the GLB magic.
pub(crate) fn is_glb(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC)
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// Splits a GLB file into its JSON text and its BIN chunk (if any).
/// Chunks after the BIN chunk are ignored, as the specification allows.
pub(crate) fn split(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), ErrorKind> {
    let bad = |m: String| ErrorKind::Parse(format!("GLB: {m}"));
    let version = u32_at(bytes, 4).ok_or_else(|| bad("truncated header".into()))?;
    if version != 2 {
        return Err(bad(format!("version {version}, only 2 is supported")));
    }
    let length = u32_at(bytes, 8).ok_or_else(|| bad("truncated header".into()))? as usize;
    if length < 12 || length > bytes.len() {
        return Err(bad(format!(
            "header says {length} bytes but the file has {} (truncated?)",
            bytes.len()
        )));
    }
    let body = &bytes[..length];
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at < body.len() {
        let (Some(len), Some(ty)) = (u32_at(body, at), u32_at(body, at + 4)) else {
            return Err(bad(format!("truncated chunk header at byte {at}")));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= body.len())
            .ok_or_else(|| {
                bad(format!(
                    "chunk at byte {at} claims {len} bytes, beyond the end of the file (truncated?)"
                ))
            })?;
        let chunk = &body[start..end];
        match (ty, json.is_some()) {
            (JSON, false) => json = Some(chunk),
            (_, false) => return Err(bad("the first chunk is not JSON".into())),
            (BIN, true) if bin.is_none() => bin = Some(chunk),
            _ => {}
        }
        // Chunks are 4-byte aligned.
        at = end.div_ceil(4) * 4;
    }
    let json = json.ok_or_else(|| bad("no JSON chunk".into()))?;
    Ok((json, bin))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(chunks: &[(u32, &[u8])]) -> Vec<u8> {
        let mut body = Vec::new();
        for (ty, data) in chunks {
            body.extend_from_slice(&(data.len() as u32).to_le_bytes());
            body.extend_from_slice(&ty.to_le_bytes());
            body.extend_from_slice(data);
            while !body.len().is_multiple_of(4) {
                body.push(b' ');
            }
        }
        let mut out = b"glTF".to_vec();
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(12 + body.len() as u32).to_le_bytes());
        out.extend(body);
        out
    }

    #[test]
    fn splits_and_rejects_truncation() {
        let f = glb(&[(JSON, b"{}"), (BIN, &[1, 2, 3, 4])]);
        let (j, b) = split(&f).unwrap();
        assert_eq!(j, b"{}");
        assert_eq!(b, Some(&[1u8, 2, 3, 4][..]));
        for cut in 0..f.len() {
            assert!(split(&f[..cut]).is_err(), "cut at {cut}");
        }
        let mut short = f.clone();
        short[8..12].copy_from_slice(&4u32.to_le_bytes());
        assert!(split(&short).is_err());
        assert!(split(&glb(&[(BIN, b"xx")])).is_err());
        let mut v1 = f;
        v1[4] = 1;
        assert!(split(&v1).unwrap_err().to_string().contains("version 1"));
    }
}
