//! `pow_llvmpipe` against powers read back from Mesa's llvmpipe
//! (`tests/data/llvmpipe_pow.txt`, see its header): every sample to the bit.

use lumen_light::pow_llvmpipe;

#[test]
fn pow_llvmpipe_gives_mesas_bits() {
    let text = include_str!("data/llvmpipe_pow.txt");
    let mut checked = 0;
    let mut wrong = Vec::new();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let mut f = line.split_whitespace();
        let s: f32 = f.next().unwrap().parse().unwrap();
        let x = f32::from_bits(u32::from_str_radix(f.next().unwrap(), 16).unwrap());
        let mesa = f32::from_bits(u32::from_str_radix(f.next().unwrap(), 16).unwrap());
        let ours = pow_llvmpipe(x, s);
        if ours.to_bits() != mesa.to_bits() {
            wrong.push(format!("{x:e}^{s}: Mesa {mesa:e}, lumen {ours:e}"));
        }
        checked += 1;
    }
    assert_eq!(checked, 600);
    assert!(
        wrong.is_empty(),
        "{} of {checked} differ: {wrong:?}",
        wrong.len()
    );
}
