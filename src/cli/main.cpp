#include <cstdio>
int main() { std::puts("focustune"); return 0; }
