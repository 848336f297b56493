/* Depth only: colour writes are masked off while the prepass draws. */
void main()
{
}
