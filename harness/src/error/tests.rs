use super::*;

#[test]
fn numbers_keep_the_digits_that_matter() {
    assert_eq!(sig(1e-5), "1e-5");
    assert_eq!(sig(-0.2940), "-0.294");
    assert_eq!(sig(1550.0), "1550");
    assert_eq!(sig(0.7), "0.7");
    assert_eq!(sig(12.3456), "12.35");
    assert_eq!(sig(2.5e6), "2.5e6");
    assert_eq!(sig(0.0), "0");
    assert_eq!(sig(0.001234), "0.001234");
}
