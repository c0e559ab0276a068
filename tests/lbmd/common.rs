//! Helpers shared by the test modules.

/// Runs a generic test function for both lattices.
#[macro_export]
macro_rules! both_lattices {
    ($name:ident, $f:ident) => {
        mod $name {
            #[test]
            fn d3q18() {
                super::$f::<lbmd::lattice::D3Q18>();
            }
            #[test]
            fn d3q19() {
                super::$f::<lbmd::lattice::D3Q19>();
            }
        }
    };
}
