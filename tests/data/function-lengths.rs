// Sizes counted by hand for tests/front/architecture.rs (the script's --file output):
// length, first line, name.
fn plain(x: f64) -> f64 {
    let y = x * 2.0;
    // a comment with a brace }
    y + 1.0
}

pub fn generic<T>(x: T) -> String
where
    T: std::fmt::Display,
{
    let s = format!("{x}");
    if s.is_empty() {
        return "{".into();
    }
    s
}
pub(crate) fn braces_in_text() -> (char, char, &'static str) {
    let a = '{';
    let b = '}';
    let s = r#"}}}"#;
    /* } */
    (a, b, s)
}

fn outer() -> u32 {
    fn inner() -> u32 {
        1
    }
    inner() + 1
}
trait T {
    fn declared(&self) -> u32;
    fn provided(&self) -> u32 {
        self.declared() + 1
    }
}
