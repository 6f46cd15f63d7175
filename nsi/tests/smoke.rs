use nodal_nsi::ascii::{read_stream, write_commands};
use nodal_nsi::diagnostic::Collect;
use nodal_nsi::*;

fn read(s: &[u8]) -> (Vec<Command>, Vec<Diagnostic>) {
    let c = Collect::default();
    let mut v: Vec<Command> = Vec::new();
    read_stream(s, "t.nsi", &mut v, &c);
    (v, c.take())
}

#[test]
fn one_line_scene() {
    let (cmds, d) = read(br#"Create "m" "mesh" SetAttribute "m" "P" "point" 2 [0 0 0 1 2 3] "nvertices" "int" 1 2 Connect "m" "" ".root" "objects" # c
SetAttributeAtTime "t" 0.5 "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]"#);
    assert!(d.is_empty(), "{d:?}");
    assert_eq!(cmds.len(), 4);
    let out = {
        let mut o = Vec::new();
        write_commands(&mut o, &cmds).unwrap();
        o
    };
    let (back, d) = read(&out);
    assert!(d.is_empty(), "{d:?}\n{}", String::from_utf8_lossy(&out));
    assert_eq!(back, cmds);
    println!("{}", String::from_utf8_lossy(&out));
}

#[test]
fn errors_resync() {
    let (cmds, d) = read(b"Create \"a\" \"mesh\"\nFoo 1 2 3\nCreate \"b\" \"mesh\"\nSetAttribute \"b\" \"x\" \"int\" 2000000000 [1 2 3] \"y\" \"float\" 1 2.5\n");
    for x in &d {
        println!("{x}");
    }
    assert_eq!(cmds.len(), 3);
    assert_eq!(d.len(), 2);
    assert_eq!(d[0].location.as_ref().unwrap().line, 2);
    assert_eq!(cmds[2].args().len(), 1);
}
